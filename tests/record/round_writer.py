"""Child process for the snapshot-round tests: one complete round, then a second one that is cut short.

``python round_writer.py full LOG``: the second round's states are large, so under the file-size
limit the parent sets (standing in for a full disk) the writer fails part of the way through it;
prints ``failed <states handed over> <message>``.

``python round_writer.py kill LOG``: prints ``writer <pid>``, then ``sent 37`` after handing the
recorder 37 of the second round's 60 states, and waits there (a slow ``get_state``) to be killed.
"""

import sys
import time

import numpy as np

from sculptor.record import Recorder, RecorderError, SessionInfo

NODES = [f"c{i // 12}.n{i % 12}" for i in range(60)]
mode, path = sys.argv[1], sys.argv[2]
rec = Recorder.create(path, SessionInfo(source="snapshot rounds"))
print("writer", rec._proc.pid, flush=True)
for i in range(600):
    rec.tick({"time": i * 0.2, "node": NODES[i % 60], "engine": "cbla", "sensors": [0.5], "output": 0.5})
rec.snapshot_round(120.0, ((node, {"round": 1, "k": k}, {"w": np.full(16, float(k))}) for k, node in enumerate(NODES)))
rec.flush()  # the first round is complete and committed
sent = 0


def second_round():
    global sent
    for k, node in enumerate(NODES):
        if mode == "kill" and k == 37:
            print("sent", k, flush=True)
            time.sleep(600)  # killed here, 37 states into the round
        time.sleep(0.05)  # a big engine's get_state takes a while: the writer's commit interval passes mid-round
        sent += 1
        yield node, {"round": 2, "k": k}, {"w": np.random.default_rng(k).random(32_768)}  # 256 KiB each


try:
    rec.snapshot_round(240.0, second_round())
    rec.close()
    print("completed", sent, flush=True)
except RecorderError as exc:
    print("failed", sent, exc, flush=True)
    try:
        rec.close()
    except RecorderError:
        pass
