"""Starting the reference policy server (scripts/serve_policy.py) on a free loopback port and
stopping it: the one launcher the study runner, the tests and the soak tool share.

    with ReferenceServer(["--policy", "zero"], log="serve.log") as server:
        subprocess.run([axisbench, "eval", ..., "--policy", server.url])

The server prints "serve_policy: listening on ws://HOST:PORT" once it listens (--port 0: the
system picks the port); its stdout and stderr go to `log` (a file appended to), or to a
temporary file when none is given. Stopping sends SIGINT, so the server prints its statistics
and writes --stats, then waits; a server that does not stop in time is killed."""

import os
import pathlib
import re
import signal
import subprocess
import tempfile
import time

from axisbench.paths import PYTHON, ROOT, SCRIPTS

START_TIMEOUT_S = 120.0  # until the address line (loading torch and a checkpoint is slow)
STOP_TIMEOUT_S = 20.0
_ADDRESS = re.compile(r"ws://[0-9.]+:\d+")


class ServerError(RuntimeError):
    """The server exited or printed no address in time; the message holds its log's tail."""


def log_tail(path, lines=25):
    try:
        text = pathlib.Path(path).read_text(errors="replace").splitlines()
    except OSError:
        return "(no log)"
    return "\n".join(text[-lines:])


class ReferenceServer:
    def __init__(self, args, log=None, start_timeout_s=START_TIMEOUT_S):
        self._tmp = None
        if log is None:
            self._tmp = tempfile.NamedTemporaryFile(prefix="serve_policy_", suffix=".log",
                                                    delete=False)
            log = self._tmp.name
        self.log = pathlib.Path(log)
        self._f = open(self.log, "a")
        self.proc = subprocess.Popen([PYTHON, str(SCRIPTS / "serve_policy.py"), "--port", "0",
                                      *map(str, args)], stdout=self._f, stderr=subprocess.STDOUT,
                                     env={**os.environ, "AXISBENCH_ROOT": str(ROOT)})
        deadline = time.monotonic() + start_timeout_s
        while time.monotonic() < deadline:
            m = _ADDRESS.search(self.log.read_text(errors="replace"))
            if m:
                self.url = m.group(0)
                return
            if self.proc.poll() is not None:
                break
            time.sleep(0.05)
        self.stop()
        raise ServerError(f"the policy server did not start; {self.log}:\n{log_tail(self.log)}")

    def stop(self):
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGINT)  # lets it print and write its statistics
            try:
                self.proc.wait(timeout=STOP_TIMEOUT_S)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        if not self._f.closed:
            self._f.close()
        if self._tmp is not None:
            self._tmp.close()
            self.log.unlink(missing_ok=True)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.stop()
