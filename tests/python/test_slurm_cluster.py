#!/usr/bin/python3
"""scripts/slurm/ under a real scheduler: a one-node Slurm cluster (Debian's slurm-wlm and
munge) started in a temporary directory: a munge key and munged with their own socket,
a generated slurm.conf (this machine as the only node, proctrack/linuxproc, task/none, job
completions logged with jobcomp/filetxt so that `sacct --completion` answers), slurmctld and
slurmd in the foreground as children of this test. Every daemon is stopped by pid at the end,
and the test fails if any process carrying this cluster's marker is left.

Needs root (slurmd starts the job steps) and the packages; elsewhere it skips, unless
AXISBENCH_REQUIRE_SYSTEM_TESTS=1 (set by .ci/run) turns the skip into a failure."""

import contextlib
import getpass
import json
import os
import pathlib
import re
import shutil
import signal
import socket
import subprocess
import tempfile
import time

import pytest
from conftest import BINARY, ROOT, harness_tree_clean, policy_server, require  # noqa: E402

PY = "/usr/bin/python3"
TASK = ROOT / "tasks/pick_up_bowl.json"
SWEEP = ROOT / "tasks/sweeps/pick_up_bowl_4x4.json"  # 16 episodes
SHARDS = 4
CANCELLED_SHARD = SHARDS - 1
TOOLS = ("mungekey", "munged", "munge", "unmunge", "slurmctld", "slurmd", "sbatch", "squeue",
         "sacct", "scancel", "scontrol", "sinfo")
MARKER = "AXISBENCH_SLURM_TEST_CLUSTER"  # in the environment of every daemon and job
TIMING_KEYS = {"wall_s", "latency_ms"}  # the only fields of a record that may differ by run
NCPUS = len(os.sched_getaffinity(0))  # the node's CPUs, as `nproc` counts them

DAEMON_START_S = 60.0    # s: munged socket, slurmctld answering, the node idle
SWEEP_DEADLINE_S = 600.0  # s: one submission, array and merge, from sbatch to the last job
DAEMON_STOP_S = 20.0     # s: from SIGTERM to exit, before SIGKILL
DRAIN_S = 60.0           # s: from scancel of what is left to an empty queue
POLL_S = 0.1             # s: between two looks at the queue or a file


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def processes_with(marker_value):
    """Pids (not this one) whose environment holds MARKER=marker_value."""
    needle = f"{MARKER}={marker_value}".encode()
    found = []
    for proc in pathlib.Path("/proc").iterdir():
        if not proc.name.isdigit() or int(proc.name) == os.getpid():
            continue
        try:
            if needle in (proc / "environ").read_bytes().split(b"\0"):
                found.append(int(proc.name))
        except OSError:  # gone, or a kernel thread
            continue
    return found


class Cluster:
    """A one-node Slurm cluster in `base` (a fresh directory); see the module docstring."""

    def __init__(self, base):
        self.base = base
        self.host = socket.gethostname().split(".")[0]
        self.daemons = []  # (name, Popen), in start order
        self.env = {k: v for k, v in os.environ.items()
                    if not k.startswith(("SLURM_", "SBATCH_", "SQUEUE_", "SACCT_", "SCANCEL_"))}
        self.env.update(SLURM_CONF=str(base / "slurm.conf"), **{MARKER: str(base)})
        self.socket = base / "munge" / "munge.socket"

    def log(self, name):
        return self.base / "log" / f"{name}.log"

    def _start(self, name, cmd):
        log = open(self.log(name), "w")
        proc = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, env=self.env,
                                start_new_session=True)
        log.close()
        self.daemons.append((name, proc))
        return proc

    def _wait_for(self, what, ready):
        deadline = time.monotonic() + DAEMON_START_S
        while time.monotonic() < deadline:
            for name, proc in self.daemons:
                if proc.poll() is not None:
                    pytest.fail(f"{name} exited ({proc.returncode}) while waiting for {what}:\n"
                                + self.log(name).read_text())
            if ready():
                return
            time.sleep(POLL_S)
        logs = "\n".join(f"--- {n}\n{self.log(n).read_text()}" for n, _ in self.daemons)
        pytest.fail(f"no {what} within {DAEMON_START_S} s\n{logs}")

    def start(self):
        # munged insists that everyone may traverse its socket's directory and that nobody
        # else may read the key.
        os.chmod(self.base, 0o711)
        for d in ("munge", "log", "state", "spool"):
            (self.base / d).mkdir(mode=0o711)
        key = self.base / "munge" / "munge.key"
        subprocess.run(["mungekey", "--create", f"--keyfile={key}"], check=True, env=self.env)
        self._start("munged", ["munged", "--foreground", f"--socket={self.socket}",
                               f"--key-file={key}", f"--pid-file={self.base}/munge/munged.pid",
                               f"--seed-file={self.base}/munge/munged.seed"])
        self._wait_for("munge socket", self.socket.exists)
        cred = subprocess.run(["munge", "-n", "-S", str(self.socket)], check=True,
                              capture_output=True, env=self.env).stdout
        subprocess.run(["unmunge", "-S", str(self.socket)], input=cred, check=True,
                       capture_output=True, env=self.env)
        self.write_conf()
        conf = self.env["SLURM_CONF"]
        self._start("slurmctld", ["slurmctld", "-D", "-f", conf])
        self._start("slurmd", ["slurmd", "-D", "-f", conf, "-N", self.host])
        self._wait_for(f"node {self.host} idle",
                       lambda: self.query(["sinfo", "-h", "-N", "-n", self.host, "-o", "%T"],
                                          check=False).strip() == "idle")

    def write_conf(self):
        b = self.base
        user = getpass.getuser()
        (b / "slurm.conf").write_text(f"""\
ClusterName=axisbench-test
SlurmctldHost={self.host}(127.0.0.1)
SlurmctldPort={free_port()}
SlurmdPort={free_port()}
SlurmUser={user}
SlurmdUser={user}
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket={self.socket}
StateSaveLocation={b}/state
SlurmdSpoolDir={b}/spool
SlurmctldPidFile={b}/slurmctld.pid
SlurmdPidFile={b}/slurmd.pid
SlurmctldLogFile={b}/log/slurmctld.file.log
SlurmdLogFile={b}/log/slurmd.file.log
MailProg=/bin/true
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/filetxt
JobCompLoc={b}/log/jobcomp.txt
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/backfill
MpiDefault=none
SwitchType=switch/none
ReturnToService=2
MinJobAge=3600
KillWait=5
InactiveLimit=0
SlurmdTimeout=300
NodeName={self.host} NodeAddr=127.0.0.1 CPUs={NCPUS} State=UNKNOWN
PartitionName=test Nodes={self.host} Default=YES MaxTime=INFINITE State=UP
""")

    def query(self, cmd, check=True, **kw):
        proc = subprocess.run(cmd, capture_output=True, text=True, env={**self.env, **kw},
                              timeout=60)
        if check and proc.returncode != 0:
            pytest.fail(f"{' '.join(cmd)} failed ({proc.returncode}):\n{proc.stdout}{proc.stderr}")
        return proc.stdout

    def in_queue(self, job_ids):
        out = self.query(["squeue", "-h", "-j", ",".join(job_ids), "-o", "%i %T"])
        return [line for line in out.splitlines() if line.strip()]

    def wait_gone(self, job_ids, out_dir, deadline_s=SWEEP_DEADLINE_S):
        deadline = time.monotonic() + deadline_s
        while (left := self.in_queue(job_ids)) and time.monotonic() < deadline:
            time.sleep(POLL_S)
        if left:
            pytest.fail(f"jobs still queued after {deadline_s} s: {left}\n" + logs_of(out_dir))

    def array_tasks(self, array_id):
        """{array index: raw job id} from scontrol (finished jobs stay known for MinJobAge)."""
        out = self.query(["scontrol", "show", "job", "-o", array_id])
        tasks = {}
        for line in out.splitlines():
            m = re.search(r"JobId=(\d+) ArrayJobId=(\d+) ArrayTaskId=(\d+)\b", line)
            if m and m.group(2) == array_id:
                tasks[int(m.group(3))] = m.group(1)
        return tasks

    def completion(self):
        """{raw job id: (state, exit code)} from `sacct --completion` (jobcomp/filetxt)."""
        out = self.query(["sacct", "--completion", "-n", "-P", "-o", "JobIDRaw,State,ExitCode"])
        states = {}
        for line in out.splitlines():
            fields = line.split("|")
            if len(fields) == 3:
                states[fields[0]] = (fields[1].split()[0], fields[2])
        return states

    def stop(self):
        """Cancels what is left, stops the daemons newest first, then kills and returns any
        process that still carries the marker."""
        names = dict((n, p) for n, p in self.daemons)
        if "slurmctld" in names and names["slurmctld"].poll() is None:
            subprocess.run(["scancel", "-u", getpass.getuser()], env=self.env, timeout=60)
            deadline = time.monotonic() + DRAIN_S
            while time.monotonic() < deadline:
                q = subprocess.run(["squeue", "-h"], capture_output=True, text=True, env=self.env,
                                   timeout=60)
                if q.returncode != 0 or not q.stdout.strip():
                    break
                time.sleep(POLL_S)
        for _, proc in reversed(self.daemons):
            if proc.poll() is None:
                proc.terminate()
                try:
                    proc.wait(timeout=DAEMON_STOP_S)
                except subprocess.TimeoutExpired:
                    proc.kill()
                    proc.wait()
        left = processes_with(self.base)
        for pid in left:
            with contextlib.suppress(ProcessLookupError):
                os.kill(pid, signal.SIGKILL)
        return left


def logs_of(out_dir):
    logs = sorted(pathlib.Path(out_dir, "logs").glob("*.log"))
    return "\n".join(f"--- {p.name}\n{p.read_text()}" for p in logs) or f"(no logs in {out_dir})"


@pytest.fixture(scope="module")
def cluster():
    require(os.geteuid() == 0, "needs root: slurmd runs the jobs' steps")
    missing = [t for t in TOOLS if shutil.which(t) is None]
    require(not missing, f"{', '.join(missing)} not found: install slurm-wlm and munge "
            "(scripts/install_deps.sh)")
    if not BINARY.exists():
        pytest.fail(f"no axisbench binary at {BINARY}: build it (scripts/build.sh)")
    c = Cluster(pathlib.Path(tempfile.mkdtemp(prefix="axisbench-slurm-")))
    try:
        c.start()
        yield c
    finally:
        left = c.stop()
        shutil.rmtree(c.base, ignore_errors=True)
        assert not left, f"processes of the test cluster were left running: {left}"


def submit(cluster, out, policy_url="", **env):
    proc = subprocess.run(["bash", str(ROOT / "scripts/slurm/submit_eval.sh"), str(SHARDS),
                           str(TASK), str(SWEEP), str(out), policy_url],
                          capture_output=True, text=True, timeout=120,
                          env={**cluster.env, "AXISBENCH": str(BINARY),
                               "CPUS_PER_TASK": str(min(2, NCPUS)), **env})
    assert proc.returncode == 0, f"submit_eval.sh failed:\n{proc.stdout}{proc.stderr}"
    m = re.search(r"submitted array (\d+) \((\d+) shards\), merge (\d+) -> ", proc.stdout)
    assert m and int(m.group(2)) == SHARDS, proc.stdout
    return m.group(1), m.group(3)


def records(path):
    return [json.loads(line) for line in pathlib.Path(path).read_text().splitlines()]


def without_timings(rec):
    return {k: v for k, v in rec.items() if k not in TIMING_KEYS}


def assert_shards_completed(cluster, array_id, out, shards=range(SHARDS)):
    tasks = cluster.array_tasks(array_id)
    done = cluster.completion()
    assert sorted(tasks) == list(range(SHARDS)), f"array {array_id}: tasks {tasks}"
    for i in shards:
        state = done.get(tasks[i])
        assert state == ("COMPLETED", "0:0"), (
            f"shard {i} (job {tasks[i]}) ended {state}; its log:\n"
            + pathlib.Path(out, "logs", f"eval_{array_id}_{i}.log").read_text())


def test_four_shards_under_slurm_merge_to_the_unsharded_run(cluster, tmp_path):
    # One server for every task: the multi-node recipe's "policy server every node can reach".
    with policy_server("--policy", "oracle", "--target", "bowl") as url:
        whole = tmp_path / "whole"
        subprocess.run([str(BINARY), "eval", "--task", str(TASK), "--sweep", str(SWEEP),
                        "--policy", url, "--out", str(whole), "--privileged", "--quiet"],
                       check=True, timeout=SWEEP_DEADLINE_S, env={**os.environ,
                                                                  "AXISBENCH_ROOT": str(ROOT)})
        out = tmp_path / "slurm"
        array_id, merge_id = submit(cluster, out, url, EVAL_ARGS="--privileged")
        cluster.wait_gone([array_id, merge_id], out)
    assert_shards_completed(cluster, array_id, out)
    assert cluster.completion().get(merge_id) == ("COMPLETED", "0:0"), logs_of(out)

    expected = {r["index"]: without_timings(r) for r in records(whole / "episodes.jsonl")}
    merged = records(out / "merged" / "episodes.jsonl")
    assert sorted(r["index"] for r in merged) == sorted(expected) == list(range(16))
    for r in merged:
        assert without_timings(r) == expected[r["index"]], f"episode {r['index']} differs"
    # Each shard ran its own slice: together they hold every episode once.
    per_shard = [records(out / f"shard_{i}" / "episodes.jsonl") for i in range(SHARDS)]
    assert sorted(r["index"] for shard in per_shard for r in shard) == list(range(16))
    assert all(per_shard), "a shard ran no episode"
    report = json.loads((out / "merged" / "report.json").read_text())
    whole_report = json.loads((whole / "report.json").read_text())
    assert report["overall"] == whole_report["overall"]
    assert report["overall"]["successes"] > 0  # the oracle: a comparison of real outcomes


def test_resubmission_after_scancel_finishes_every_episode_once(cluster, tmp_path):
    out = tmp_path / "slurm"
    # A server per task, started by the job itself (the other recipe).
    env = {"SERVER_ARGS": "--policy zero"}
    array_id, merge_id = submit(cluster, out, **env)
    shard = out / f"shard_{CANCELLED_SHARD}" / "episodes.jsonl"
    target = f"{array_id}_{CANCELLED_SHARD}"
    deadline = time.monotonic() + SWEEP_DEADLINE_S
    # Cancel the shard in the middle: once it has recorded an episode (4 full-length episodes
    # a shard leave seconds between the first record and the shard's end).
    while not (shard.exists() and shard.read_text().count("\n") >= 1):
        assert time.monotonic() < deadline, "the shard recorded nothing\n" + logs_of(out)
        time.sleep(POLL_S)
    cluster.query(["scancel", target])
    cluster.wait_gone([array_id, merge_id], out)
    tasks = cluster.array_tasks(array_id)
    done = cluster.completion()
    assert done.get(tasks[CANCELLED_SHARD], ("?",))[0] == "CANCELLED", (done, tasks)
    assert_shards_completed(cluster, array_id, out,
                            shards=[i for i in range(SHARDS) if i != CANCELLED_SHARD])
    # The merge could never run: Slurm cancelled it for its dependency.
    assert done.get(merge_id, ("?",))[0] == "CANCELLED", done
    assert not (out / "merged").exists()
    partial = records(shard)
    assert 1 <= len(partial) < 16 // SHARDS, f"{len(partial)} episodes before the cancel"

    array_id, merge_id = submit(cluster, out, **env)
    cluster.wait_gone([array_id, merge_id], out)
    assert_shards_completed(cluster, array_id, out)
    assert cluster.completion().get(merge_id) == ("COMPLETED", "0:0"), logs_of(out)
    merged = records(out / "merged" / "episodes.jsonl")
    assert sorted(r["index"] for r in merged) == list(range(16))
    # The records from before the cancel were kept, not run again (wall times included).
    resumed = {r["index"]: r for r in records(shard)}
    for r in partial:
        assert resumed[r["index"]] == r
    assert len(resumed) == 16 // SHARDS


def test_a_frozen_suite_in_shards_under_slurm_scores_as_one_run(cluster, tmp_path):
    from test_suite import EPISODES, SUITE  # the small suite of test_suite.py
    suite = tmp_path / "pytest_suite.json"
    suite.write_text(json.dumps(SUITE))
    env = {**os.environ, "AXISBENCH_ROOT": str(ROOT)}
    subprocess.run([str(BINARY), "suite", "freeze", "--suite", str(suite)], check=True,
                   capture_output=True, timeout=120, env=env)
    whole = tmp_path / "whole"
    subprocess.run([str(BINARY), "suite", "run", "--suite", str(suite), "--policy", "expert",
                    "--out", str(whole), "--quiet"], check=True, capture_output=True,
                   timeout=SWEEP_DEADLINE_S, env=env)
    out = tmp_path / "slurm"
    proc = subprocess.run(["bash", str(ROOT / "scripts/slurm/submit_suite.sh"), str(SHARDS),
                           str(suite), str(out), "expert"],
                          capture_output=True, text=True, timeout=120,
                          env={**cluster.env, "AXISBENCH": str(BINARY), "LABEL": "expert",
                               "CPUS_PER_TASK": str(min(2, NCPUS))})
    assert proc.returncode == 0, f"submit_suite.sh failed:\n{proc.stdout}{proc.stderr}"
    m = re.search(r"submitted array (\d+) \((\d+) shards\), score (\d+) -> ", proc.stdout)
    assert m and int(m.group(2)) == SHARDS, proc.stdout
    array_id, score_id = m.group(1), m.group(3)
    cluster.wait_gone([array_id, score_id], out)
    done = cluster.completion()
    assert len(cluster.array_tasks(array_id)) == SHARDS
    for task in cluster.array_tasks(array_id).values():
        assert done.get(task) == ("COMPLETED", "0:0"), logs_of(out)
    assert done.get(score_id) == ("COMPLETED", "0:0"), logs_of(out)
    card = json.loads((out / "scorecard.json").read_text())
    expected = json.loads((whole / "scorecard.json").read_text())
    assert card["label"] == "expert" and card["complete"]
    assert card["ranked"] is harness_tree_clean()  # an edited working copy ranks nothing
    assert card["episodes"] == {"done": EPISODES, "total": EPISODES}
    assert card["outcomes"] == expected["outcomes"]
    assert 0 < sum(card["outcomes"].values()) < EPISODES
