"""tests/conftest.py's `require`: a missing program skips with the package to install, and fails under CI."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from tests.conftest import REQUIRE_ALL, require
from tests.programs import PACKAGES, packages

ROOT = Path(__file__).resolve().parents[1]


def test_a_program_on_path_is_enough(tmp_path, monkeypatch):
    (tmp_path / "dot").write_text("#!/bin/sh\n")
    (tmp_path / "dot").chmod(0o755)
    monkeypatch.setenv("PATH", str(tmp_path))
    monkeypatch.setenv(REQUIRE_ALL, "1")
    require("dot")


def test_a_missing_program_skips_naming_the_package(tmp_path, monkeypatch):
    monkeypatch.setenv("PATH", str(tmp_path))
    monkeypatch.delenv(REQUIRE_ALL, raising=False)
    with pytest.raises(pytest.skip.Exception) as caught:
        require("make", "arm-none-eabi-g++")
    assert str(caught.value) == ("needs make, arm-none-eabi-g++: apt-get install make gcc-arm-none-eabi "
                                 "libnewlib-arm-none-eabi libstdc++-arm-none-eabi-newlib")


def test_under_ci_a_missing_program_fails(tmp_path, monkeypatch):
    monkeypatch.setenv("PATH", str(tmp_path))
    monkeypatch.setenv(REQUIRE_ALL, "1")
    with pytest.raises(pytest.fail.Exception, match=r"needs dot: apt-get install graphviz \(SCULPTOR_REQUIRE_ALL=1"):
        require("dot")


def test_ci_installs_every_package_then_allows_no_skip():
    ci = (ROOT / ".ci" / "run").read_text().splitlines()
    assert "packages=$(python3 tests/programs.py)" in ci and any("apt-get install" in line and '$packages' in line
                                                               for line in ci)
    assert ci.index(f"export {REQUIRE_ALL}=1") < ci.index("python -m pytest -q")


def test_the_table_prints_each_package_once():
    done = subprocess.run([sys.executable, str(ROOT / "tests" / "programs.py")], capture_output=True, text=True, check=True)
    assert done.stdout.split() == packages() and len(set(packages())) == len(packages()) >= len(PACKAGES)


@pytest.mark.parametrize("require_all, outcome, code", [("", "1 skipped", 0), ("1", "1 failed", 1)])
def test_a_whole_pytest_run_skips_or_fails(tmp_path, require_all, outcome, code):
    """The README's command on a machine without Graphviz: a skip with its reason; under CI a failure."""
    test = tmp_path / "test_needs_dot.py"
    test.write_text("from tests.conftest import require\n\n\ndef test_draw():\n    require('dot')\n")
    env = {**os.environ, "PATH": str(tmp_path), "PYTHONPATH": str(ROOT), REQUIRE_ALL: require_all}
    done = subprocess.run([sys.executable, "-m", "pytest", "-q", "-rs", "-p", "no:cacheprovider", str(test)],
                          cwd=tmp_path, env=env, capture_output=True, text=True, timeout=120)
    assert done.returncode == code, done.stdout
    assert outcome in done.stdout and "needs dot: apt-get install graphviz" in done.stdout
