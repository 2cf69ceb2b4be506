"""Child process for the crash test: records ticks at RATE per second until killed.

RATE is ~30 times the 60-node test bed's node ticks per second, so the
one-second bound is tested well above real use; flat out, what is in flight
in the pipe would depend on how fast the machine is. Prints "<tick index>
<monotonic time>" after every 200 ticks it has handed to the recorder, so
the parent knows what had been submitted when.
"""

import sys
import time

import numpy as np

from sculptor.record import Recorder, SessionInfo

path = sys.argv[1]
RATE = 2000.0
rec = Recorder.create(path, SessionInfo(source="crash test"))
i, start = 0, time.monotonic()
while True:
    rec.tick({"time": i * 0.01, "node": f"c{i % 4}.n{i % 15}", "engine": "cbla", "sensors": [0.5, 0.1],
              "output": (i % 100) / 100, "prediction": [0.4, 0.1], "error": 0.1, "region": i % 3, "regions": 3,
              "action_value": 0.01, "best_action": 0.2, "epsilon": 0.3, "explored": i % 2, "relative_action_value": 1.0,
              "m_max": 1.0, "idle": 0})
    if i % 5000 == 0:
        rec.snapshot(f"c{i % 4}.n{i % 15}", {"i": i}, {"w": np.full(50, float(i))}, time=i * 0.01)
    if i % 200 == 0:
        print(i, time.monotonic(), flush=True)
        time.sleep(max(0.0, start + i / RATE - time.monotonic()))
    i += 1
