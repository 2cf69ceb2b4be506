"""The README's commands work: the main job runs as written, and CI runs the README's test command."""

from __future__ import annotations

import os
import re
import shlex
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text()
SETUP = "python3 -m venv .venv && . .venv/bin/activate && pip install -e '.[test]' && "


def _setup_commands() -> list[str]:
    return [line.strip() for line in README.splitlines() if line.strip().startswith(SETUP)]


def test_readme_gives_the_two_setup_commands():
    commands = _setup_commands()
    assert len(commands) == 2, commands
    assert any("sculptor simulate" in c for c in commands)
    assert commands[1].endswith("python -m pytest -q")


def test_ci_runs_the_readme_test_command():
    test_command = _setup_commands()[1].removeprefix(SETUP)
    ci = (ROOT / ".ci" / "run").read_text().splitlines()
    assert test_command in [line.strip() for line in ci]


def test_the_main_job_runs_as_written(tmp_path):
    """Runs the main job's sculptor commands (after the install) in a scratch folder."""
    main_job = _setup_commands()[0].removeprefix(SETUP)
    (tmp_path / "examples").symlink_to(ROOT / "examples")
    bin_dir = Path(sys.executable).parent
    env = {**os.environ, "PATH": f"{bin_dir}{os.pathsep}{os.environ.get('PATH', '')}"}
    outputs = []
    for command in main_job.split(" && "):
        argv = shlex.split(command)
        assert argv[0] == "sculptor", command
        done = subprocess.run(argv, cwd=tmp_path, env=env, capture_output=True, text=True, timeout=600)
        assert done.returncode == 0, f"{command}\n{done.stdout}\n{done.stderr}"
        outputs.append(done.stdout)
    # the analysis of the trigger window names every cluster of the test bed
    for cluster in ("c1", "c2", "c3", "c4"):
        assert re.search(rf"cluster {cluster}\b", outputs[-1]), outputs[-1]
