"""Testing aids: faults the server injects into chosen requests (--fault KIND), so that the
harness's handling of a misbehaving server can be tested against the real one."""

import asyncio
import json

import numpy as np

FAULTS = ("nan", "bad-shape", "text-error", "hang", "delay", "close",
          "batch-short", "entry-nan", "entry-missing")
BATCH_FAULTS = ("batch-short", "entry-nan", "entry-missing")
ENTRY_FAULTS = ("entry-nan", "entry-missing")  # they hit entry --fault-entry alone

HELP = """testing aids (--fault KIND hits --fault-count requests from --fault-after on, every
--fault-every-th of them; requests are numbered from 0 across all connections):
  nan         the first action entry is NaN (in a batched reply, every entry's)
  bad-shape   actions of shape (3, 5)
  text-error  the request raises: a text frame with the traceback, then close (code 1011)
  hang        never reply (the handler ends when the client disconnects)
  delay       reply after --fault-delay seconds
  close       close the connection (code 1000) instead of replying
  batch-short a batched reply with one entry fewer than the request had
  entry-nan   entry --fault-entry of a batched reply has a NaN action
  entry-missing  entry --fault-entry of a batched reply has no "actions"
Every reply carries "request_index", the request's number. --fault-log FILE appends one JSON
line per request the fault hit: {"request_index", "fault", "episodes"}, the episodes
("observation/episode") of the observations it hit, in the request's order."""


class InjectedFault(RuntimeError):
    pass


def _episode_of(observation):
    """An observation's "observation/episode" as an int (None when it has none)."""
    episode = observation.get("observation/episode") if isinstance(observation, dict) else None
    return None if episode is None else int(episode)


class Faults:
    """Which requests (numbered from 0 across all connections) get the fault, and what it does
    to the reply."""

    def __init__(self, args):
        self.kind = args.fault
        self.after = args.fault_after
        self.count = args.fault_count
        self.every = args.fault_every
        self.delay = args.fault_delay
        self.entry = args.fault_entry
        self.log = args.fault_log

    def applies(self, index: int) -> bool:
        """Whether request `index` is hit: the k-th request from --fault-after on with k a
        multiple of --fault-every, among the first --fault-count such (0: all)."""
        if self.kind is None or index < self.after or (index - self.after) % self.every:
            return False
        return self.count == 0 or (index - self.after) // self.every < self.count

    def record(self, fault, index, observations):
        """Appends the hit to --fault-log: the episodes of the observations `fault` hit (an
        entry fault hits one entry; any other fault, every observation of the request)."""
        if self.log is None:
            return
        if fault in ENTRY_FAULTS:
            observations = [observations[min(self.entry, len(observations) - 1)]]
        line = {"request_index": index, "fault": fault,
                "episodes": [_episode_of(o) for o in observations]}
        with open(self.log, "a") as f:
            f.write(json.dumps(line) + "\n")

    async def apply(self, fault, reply, websocket):
        """The reply to send after `fault` (None: no fault), or None when no reply is to be
        sent."""
        if fault is None:
            return reply
        entries = reply.get("batch")
        if fault in BATCH_FAULTS and entries is None:
            raise InjectedFault(f"injected fault {fault} needs a batched request")
        if fault == "batch-short":
            reply["batch"] = entries[:-1]
        elif fault == "entry-nan":
            entry = entries[min(self.entry, len(entries) - 1)]
            entry["actions"] = entry["actions"].copy()
            entry["actions"].flat[0] = np.nan
        elif fault == "entry-missing":
            entries[min(self.entry, len(entries) - 1)].pop("actions")
        elif fault == "nan":
            for entry in reply["batch"] if entries is not None else [reply]:
                entry["actions"] = entry["actions"].copy()
                entry["actions"].flat[0] = np.nan
        elif fault == "bad-shape":
            reply["actions"] = np.zeros((3, 5), dtype=np.float32)
        elif fault == "text-error":
            raise InjectedFault("injected fault: text-error")
        elif fault == "hang":
            await websocket.wait_closed()  # never reply; end when the client goes away
            return None
        elif fault == "delay":
            await asyncio.sleep(self.delay)
        elif fault == "close":
            await websocket.close(code=1000, reason="injected fault: close")
            return None
        return reply
