"""`sculptor devices / poke / sample / run` through click's CliRunner, against host-built firmware."""

import json

from click.testing import CliRunner

from sculptor.cli import main

from tests.firmware.harness import on_periods

from .hostfw import REPO

LIGHT = """
sculpture "one light on a pty"
board teensy {{ port = "{port}"  protocol = 2 }}
ambient_light als {{ pin = "A0"  range = 0..4095 }}
high_power_led led {{ pin = "pwm0" }}
node light : light {{
    output = led
    inputs = [als]
    period = 50 ms
    samples = 1
    start = prescribed
    prescribed {{
        when als > 1000 until als < 800 {{ set 100 % }}
        otherwise {{ off }}
    }}
}}
"""


def invoke(*args):
    return CliRunner().invoke(main, [str(a) for a in args], catch_exceptions=False)


def test_devices_lists_identity_port_map_and_counters(board):
    result = invoke("devices", "--port", board.pty)
    assert result.exit_code == 0, result.output
    assert "b0" in result.output and "2.0.0" in result.output
    assert "0-7 led/sma/motor (8-bit)" in result.output and "36-41 acc" in result.output
    assert "host timeouts" in result.output


def test_devices_with_nothing_found_says_how_to_look():
    result = invoke("devices")
    assert result.exit_code == 1 and "no Teensy boards found" in result.output and "hint:" in result.output


def test_udev_rules_for_a_declared_sculpture():
    result = invoke("devices", "--udev", REPO / "examples" / "testbed.sculpt")
    assert result.exit_code == 0
    assert result.output.count('SYMLINK+="sculptor-') == 4 and 'ATTRS{serial}=="201603"' in result.output


def test_poke_drives_one_pin_then_everything_safe(board):
    result = invoke("poke", board.pty, "pwm2", "0.5", "--kind", "led", "--hold", "0.2s")
    assert result.exit_code == 0, result.output
    assert "port 2" in result.output and "value 2048" in result.output
    assert 2048 in board.values_seen(2) and board.wait_for(lambda: board.output(2) == 0)
    assert board.switched_off_by_host(2)


def test_poke_without_a_kind_is_refused_with_the_fix(board):
    result = invoke("poke", board.pty, "pwm2", "0.5")
    assert result.exit_code == 2 and "--kind" in result.output and "Traceback" not in result.output


def test_poke_of_a_declared_channel(board, tmp_path):
    sculpt = tmp_path / "light.sculpt"
    sculpt.write_text(LIGHT.format(port=board.pty))
    result = invoke("poke", "teensy", "led", "0.25", "-f", sculpt, "--hold", "100ms")
    assert result.exit_code == 0, result.output
    assert 1024 in board.values_seen(0)


def test_sample_reads_the_simulated_inputs(board):
    board.set_input(26, 3000)
    board.set_input(37, 256, 0, 0x10000 - 256)
    result = invoke("sample", board.pty, "-n", "3", "--interval", "10ms")
    assert result.exit_code == 0, result.output
    header, *rows = result.output.strip().splitlines()
    columns = header.split("\t")
    assert len(rows) == 3 and columns[0] == "t"
    last = dict(zip(columns, rows[-1].split("\t")))
    assert last["port26"] == "3000" and last["port37.x"] == "1" and last["port37.z"] == "-1"


def test_a_missing_declared_board_names_it(tmp_path):
    sculpt = tmp_path / "light.sculpt"
    sculpt.write_text(LIGHT.format(port="/dev/sculptor-unplugged"))
    result = invoke("run", sculpt, "--duration", "1s", "--no-live", "--no-log")
    assert result.exit_code == 1 and "board teensy" in result.output and "sculptor devices" in result.output


def test_run_drives_the_board_and_ends_safe(board, tmp_path):
    board.set_input(24, 2000)
    sculpt = tmp_path / "light.sculpt"
    sculpt.write_text(LIGHT.format(port=board.pty))
    log = tmp_path / "run.sqlite"
    result = invoke("run", sculpt, "--duration", "1.5s", "--log", log)
    assert result.exit_code == 0, result.output
    assert "node ticks" in result.output
    from sculptor.record import LogReader

    reader = LogReader(log)
    assert reader.session().backend == "teensy"
    (ticks,) = reader.query("SELECT count(*) FROM ticks")[0]
    skipped = sum(json.loads(d)["missed"] for d, in reader.query(
        "SELECT data FROM events WHERE kind = 'overrun' AND source LIKE 'nodes@%'"))
    reader.close()
    assert ticks >= 5 and ticks + skipped >= 29  # 1.5 s of a 50 ms node: each deadline ticked, or was skipped and said so
    assert 4095 in board.values_seen(0)  # the bright room switched the light on
    assert board.wait_for(lambda: board.output(0) == 0, timeout=1.0)  # and the run ended with it safe ...
    assert board.switched_off_by_host(0)  # ... set so by the host, not by the board's own timeout


LEARNING_LIGHT = """
sculpture "a learning light on a pty"
board teensy {{ port = "{port}"  protocol = 2 }}
ambient_light als {{ pin = "A0"  range = 0..4095 }}
high_power_led led {{ pin = "pwm0" }}
led_driver led_drv {{ drives = led  rate = 0.5 }}
node light : light {{
    output = led_drv
    inputs = [als]
    period = 50 ms
    samples = 1
    cbla {{ model = linear  actions = range(0, 1, count = 100)  activation = none }}
}}
"""


def test_a_run_resumes_what_the_last_run_learnt(board, tmp_path):
    from sculptor.record import LogReader

    sculpt = tmp_path / "learning.sculpt"
    sculpt.write_text(LEARNING_LIGHT.format(port=board.pty))
    log = tmp_path / "show.sqlite"
    first = invoke("run", sculpt, "--duration", "1s", "--no-live", "--log", log)
    assert first.exit_code == 0, first.output
    assert len(board.values_seen(0) - {0}) >= 3  # the learner tried several LED levels
    second = invoke("run", sculpt, "--duration", "0.5s", "--no-live", "--resume", log)
    assert second.exit_code == 0, second.output
    reader = LogReader(log)
    sessions = reader.sessions()
    (snapshots,) = reader.query("SELECT count(*) FROM snapshots")[0]
    reader.close()
    assert len(sessions) == 2 and sessions[1].resumed_from == sessions[0].id and snapshots >= 2


def test_an_led_on_a_port_the_layout_does_not_free_is_limited_like_a_wire(firmware):
    # defect 1: `poke PORT pwm8 1.0 --kind led --hold 6s` held port 8 at 4095 for 6 s on a default build
    from .hostfw import HostFirmware

    with HostFirmware(firmware, board_id="b0", args=("--ceilings", "300,1000,333,1000")) as board:
        result = invoke("poke", board.pty, "pwm8", "1.0", "--kind", "led", "--hold", "1s")
        assert result.exit_code == 0, result.output
        assert "the board limited it" in result.output and "layout write" in result.output
        on = [span for span in on_periods(board.outputs(8), 10**9) if span[1] > span[0]]
        # the host build's loop sleeps up to 1 ms between passes (a Teensy's does not), so a period may
        # touch a millisecond more in real time; on the fake clock the figure is exact (test_limits.py)
        assert on and all(b - a + 1 <= 300 + 2 for a, b in on)


def test_a_board_fresh_from_a_reset_holds_its_limited_ports(firmware):
    from .hostfw import HostFirmware

    with HostFirmware(firmware, board_id="b0", cold=False) as board:
        result = invoke("poke", board.pty, "pwm8", "1.0", "--kind", "sma_wire", "--hold", "0.3s")
        assert result.exit_code == 0, result.output
        assert "the board limited it" in result.output and "held after a reset" in result.output
        assert board.values_seen(8) <= {0}


def test_the_layout_is_written_from_the_file_shown_and_kept_across_a_power_cycle(firmware, tmp_path):
    from .hostfw import HostFirmware

    store = tmp_path / "eeprom.bin"
    sculpt = tmp_path / "fin.sculpt"
    with HostFirmware(firmware, board_id="b0", args=("--store", str(store))) as board:
        sculpt.write_text(FIN.format(port=board.pty))
        assert "build default" in invoke("layout", "show", board.pty).output
        written = invoke("layout", "write", "-f", sculpt, "--yes")
        assert written.exit_code == 0, written.output
        assert "teensy: frees of SMA limits (limited now) port 2: motor (vibration_motor)" in written.output
        assert "layout (stored): free ports 2; limited ports 0-1, 3-23" in written.output
        board.wait_for(lambda: False, timeout=0.2)  # the slot is written one byte per loop pass
    with HostFirmware(firmware, board_id="b0", args=("--store", str(store))) as board:
        listed = invoke("devices", "--port", board.pty)
        assert "layout (stored): free ports 2;" in listed.output
        assert invoke("layout", "write", board.pty, "--default", "--yes").output.count("build default") == 2
        bad = invoke("layout", "write", board.pty, "--free", "0-30")
        assert bad.exit_code == 2 and "output ports are 0-23" in bad.output


def test_a_port_held_by_another_program_is_refused_naming_it(board):
    # defect 9: while a plain serial.Serial(port) held the port, `sculptor poke` succeeded
    import subprocess
    import sys

    holder = subprocess.Popen([sys.executable, "-c", f"import serial, sys, time; s = serial.Serial({board.pty!r}); "
                               "print('open', flush=True); time.sleep(30)"], stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline().strip() == "open"
        result = invoke("poke", board.pty, "pwm2", "0.5", "--kind", "led", "--hold", "0.1s")
        assert result.exit_code == 1
        assert "already in use by another program" in result.output and f"pid {holder.pid}" in result.output
        assert board.values_seen(2) <= {0}
    finally:
        holder.kill()
        holder.wait()


FIN = """
sculpture "one fin on a pty"
board teensy {{ port = "{port}" }}
sma_wire left {{ pin = "pwm0" }}
sma_wire right {{ pin = "pwm1" }}
vibration_motor motor {{ pin = "pwm2" }}
ir_proximity ir {{ pin = "A0" }}
sma_controller cl {{ drives = left }}
sma_controller cr {{ drives = right }}
led_driver md {{ drives = motor }}
node l : half_fin {{ output = cl  inputs = [ir] }}
node r : half_fin {{ output = cr  inputs = [ir] }}
node m : reflex {{ output = md  inputs = [ir] }}
"""


def test_a_run_warns_of_an_led_the_board_layout_limits_and_records_it(firmware, tmp_path):
    from sculptor.record import LogReader

    from .hostfw import HostFirmware

    with HostFirmware(firmware, board_id="b0") as board:  # the default build: every output limited
        sculpt = tmp_path / "light.sculpt"
        sculpt.write_text(LIGHT.format(port=board.pty))
        log = tmp_path / "run.sqlite"
        result = invoke("run", sculpt, "--duration", "0.5s", "--no-live", "--log", log)
    assert result.exit_code == 0, result.output
    assert "warning: board teensy's layout limits led (port 0) like SMA wires" in result.output
    assert "sculptor layout write" in result.output
    reader = LogReader(log)
    events = reader.query("SELECT data FROM events WHERE kind = 'board'")
    reader.close()
    assert any(json.loads(d).get("condition") == "layout" for d, in events)


def test_a_layout_write_that_frees_ports_lists_them_and_asks_first(firmware, tmp_path, monkeypatch):
    # review 17, finding 1: `layout write -f FILE` freed every port the file calls an LED, without a word; a wrong
    # file (or the wrong board) left a wire unlimited
    from sculptor.cli import hardware

    from .hostfw import HostFirmware

    with HostFirmware(firmware, board_id="b0") as board:  # the default build: every output limited
        sculpt = tmp_path / "fin.sculpt"
        sculpt.write_text(FIN.format(port=board.pty))
        refused = invoke("layout", "write", "-f", sculpt)  # no terminal (CliRunner), no --yes
        assert refused.exit_code == 1 and "port 2: motor (vibration_motor)" in refused.output
        assert "no terminal to ask on" in refused.output and "--yes" in refused.output
        monkeypatch.setattr(hardware, "_can_ask", lambda: True)
        declined = CliRunner().invoke(main, ["layout", "write", "-f", str(sculpt)], input="n\n")
        assert declined.exit_code == 1 and "Write?" in declined.output
        assert "build default" in invoke("layout", "show", board.pty).output  # nothing was written
        agreed = CliRunner().invoke(main, ["layout", "write", "-f", str(sculpt)], input="y\n")
        assert agreed.exit_code == 0 and "layout (stored): free ports 2;" in agreed.output
        again = invoke("layout", "write", "-f", sculpt)  # frees nothing the board limits now: nothing to ask
        assert again.exit_code == 0 and "frees of SMA limits" not in again.output
