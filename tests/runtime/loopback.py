"""A tiny deterministic sculpture for runtime tests: each light sensor sees its own LED,
IR sensors see scheduled objects. It records every exchange so tests can check the I/O."""

from __future__ import annotations

from sculptor.contracts.backend import BoardReading


class Loopback:
    def __init__(self, objects=()):
        self.objects = list(objects)  # (sensor, start, end)
        self.exchanges = []  # (board, t, outputs)
        self.safe = False
        self.closed = False

    def start(self, graph, seed):
        self.inputs = {b.name: [] for b in graph.boards}
        board_of = {d.name: d.board for d in graph.devices}
        for c in graph.channels:
            if c.direction == "input":
                self.inputs[board_of[c.device]].append(c.name)

    def exchange(self, board, outputs, t):
        self.exchanges.append((board, t, dict(outputs)))
        values = {}
        for name in self.inputs[board]:
            if name.endswith(".als"):
                values[name] = 200.0 + 3000.0 * outputs.get(name[: -len("als")] + "led", 0.0)
            else:
                near = any(s == name and a <= t < b for s, a, b in self.objects)
                values[name] = 2500.0 if near else 100.0
        return BoardReading(values)

    def safe_state(self):
        self.safe = True

    def close(self):
        self.closed = True
