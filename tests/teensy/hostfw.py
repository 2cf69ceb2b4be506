"""The host build of the firmware as a test fixture: build it, run boards on ptys, watch their pins.

Each :class:`HostBoard` is a real ``sculptor-fw`` process; its stdout
reports every change of a driven output (``out <ms> <port> <value>``) and
events (``event <ms> <name> <detail>``), its stdin sets simulated inputs.
"""

from __future__ import annotations

import subprocess
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]


def build_firmware(build_dir: Path) -> Path:
    """``make host`` into ``build_dir``; returns the binary (fails loudly when it cannot build)."""
    result = subprocess.run(
        ["make", "-s", "-C", str(REPO / "firmware"), "host", f"BUILD={build_dir}"],
        capture_output=True,
        text=True,
    )
    assert result.returncode == 0, f"host firmware build failed:\n{result.stdout}\n{result.stderr}"
    return build_dir / "host" / "sculptor-fw"


@dataclass
class HostBoard:
    """One running host firmware on its own pty."""

    binary: Path
    board_id: str = "b0"
    pty: str = ""
    outputs: dict[int, int] = field(default_factory=dict)
    history: list[tuple[int, int]] = field(default_factory=list)  # (port, value) of every change
    events: list[str] = field(default_factory=list)
    lines: list[tuple[str, ...]] = field(default_factory=list)  # every out and event line, in order

    def __post_init__(self) -> None:
        self._proc = subprocess.Popen(
            [str(self.binary), "--id", self.board_id],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            text=True,
            bufsize=1,
        )
        ready = self._proc.stdout.readline()
        assert ready.startswith("ready pty="), f"firmware did not start: {ready!r}"
        self.pty = ready.split("=", 1)[1].strip()
        self._lock = threading.Lock()
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()

    def _read(self) -> None:
        for line in self._proc.stdout:
            parts = line.split()
            with self._lock:
                self.lines.append(tuple(parts))
                if parts[:1] == ["out"] and len(parts) == 4:
                    port, value = int(parts[2]), int(parts[3])
                    self.outputs[port] = value
                    self.history.append((port, value))
                elif parts[:1] == ["event"]:
                    self.events.append(" ".join(parts[2:]))

    def command(self, line: str) -> None:
        self._proc.stdin.write(line + "\n")
        self._proc.stdin.flush()

    def set_input(self, port: int, *words: int) -> None:
        """Set a simulated input: one 12-bit count, or three int16 words for an accelerometer."""
        self.command("in " + " ".join(str(w) for w in (port, *words)))

    def output(self, port: int) -> int:
        with self._lock:
            return self.outputs.get(port, 0)

    def values_seen(self, port: int) -> set[int]:
        with self._lock:
            return {v for p, v in self.history if p == port}

    def switched_off_by_host(self, port: int) -> bool:
        """True when ``port`` last went from on to 0 before the board's own host timeout fired.

        Tells a host's safe-state command apart from the firmware making
        itself safe after 200 ms of silence, however slow the machine is.
        """
        with self._lock:
            lines = list(self.lines)
        on = [i for i, ln in enumerate(lines) if ln[0] == "out" and int(ln[2]) == port and ln[3] != "0"]
        if not on:
            return False
        after = lines[on[-1] + 1 :]
        off = next((i for i, ln in enumerate(after) if ln[0] == "out" and int(ln[2]) == port), None)
        timeout = next((i for i, ln in enumerate(after) if ln[:1] == ("event",) and ln[2] == "safe"), None)
        return off is not None and (timeout is None or off < timeout)

    def wait_for(self, predicate, timeout: float = 2.0) -> bool:
        """Poll ``predicate()`` until it holds or ``timeout`` seconds pass."""
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            if predicate():
                return True
            time.sleep(0.005)
        return predicate()

    def stop(self) -> None:
        if self._proc.poll() is None:
            self.command("quit")
            try:
                self._proc.wait(timeout=2)
            except subprocess.TimeoutExpired:
                self._proc.kill()
                self._proc.wait()
        self._reader.join(timeout=2)

    @property
    def alive(self) -> bool:
        return self._proc.poll() is None


def board_graph(pty: str, name: str = "b0", protocol: int = 1):
    """A one-board graph with one of each device kind, wired to the Control Module pins."""
    from sculptor.graph import Board, Channel, Device, Graph, SmaLimits

    def dev(dname, kind, pin, rng, units, sma=None, axes=False):
        chans = tuple(f"{name}.{dname}.{a}" for a in "xyz") if axes else (f"{name}.{dname}",)
        return Device(f"{name}.{dname}", kind, name, pin, None, rng, units, None, sma, chans)

    devices = (
        dev("led", "led", "3", (0.0, 1.0), "level"),
        dev("sma", "sma_wire", "pca:0", (0.0, 1.0), "level", SmaLimits(2.0, 10.0, 0.2, 2.0)),
        dev("ir", "ir_proximity", "14", (0.0, 4095.0), "counts"),
        dev("als", "ambient_light", "A1", (0.0, 4095.0), "counts"),
        dev("acc", "accelerometer", "0", (-2.0, 2.0), "g", axes=True),
    )
    channels = []
    for d in devices:
        direction = "output" if d.kind in ("led", "sma_wire") else "input"
        for c in d.channels:
            axis = c.rsplit(".", 1)[1] if d.kind == "accelerometer" else None
            channels.append(Channel(c, d.name, direction, axis, d.range))
    return Graph(
        sculpture="test", boards=(Board(name, None, "teensy3.2", None, pty, protocol),),
        devices=devices, channels=tuple(channels), drivers=(), nodes=(), activities=(), links=(),
        clusters=(), link_set=None, link_sets=(), profile=None, profiles=(),
    )


