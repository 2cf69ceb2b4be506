"""The package as users get it: its version, its package data, and a built wheel that runs from any folder."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import sysconfig
import tomllib
import venv
import zipfile
from pathlib import Path

import pytest
from click.testing import CliRunner

import sculptor
from sculptor.backends.sim.shipped import ScenarioNotFound, find_scenario, shipped_scenarios
from sculptor.cli import main

ROOT = Path(__file__).resolve().parents[1]
PACKAGE_DATA = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]["package-data"]["sculptor"]


def test_version_comes_from_package_metadata():
    result = CliRunner().invoke(main, ["--version"])
    assert result.exit_code == 0
    assert sculptor.__version__ in result.output


@pytest.mark.parametrize("pattern", PACKAGE_DATA)
def test_every_package_data_glob_matches_files(pattern):
    """A glob that matches nothing ships nothing (``scenarios/*.json`` did, while the scenarios were .toml)."""
    assert sorted((ROOT / "sculptor").glob(pattern)), f"pyproject.toml's package-data {pattern!r} matches no file"


def test_shipped_scenarios_are_found_by_name_from_anywhere(tmp_path):
    copied = tmp_path / "copied.sculpt"
    copied.write_text("")
    assert find_scenario("single_trigger", copied).read_text() == (ROOT / "examples/scenarios/single_trigger.toml").read_text()
    assert find_scenario("single_trigger.toml").name == "single_trigger.toml"
    assert shipped_scenarios() == sorted(p.stem for p in (ROOT / "examples" / "scenarios").glob("*.toml"))


def test_a_scenario_beside_the_file_comes_before_the_shipped_one_and_a_path_before_both(tmp_path):
    (tmp_path / "scenarios").mkdir()
    own = tmp_path / "scenarios" / "single_trigger.toml"
    own.write_text("[scenario]\n")
    assert find_scenario("single_trigger", tmp_path / "mine.sculpt") == own
    assert find_scenario(str(own), tmp_path / "elsewhere" / "mine.sculpt") == own


def test_an_unknown_scenario_names_the_places_and_the_shipped_ones(tmp_path):
    with pytest.raises(ScenarioNotFound) as caught:
        find_scenario("single_trigge", tmp_path / "mine.sculpt")
    assert caught.value.exit_code == 2
    assert str(tmp_path / "scenarios" / "single_trigge.toml") in caught.value.message
    assert "single_trigger" in caught.value.hint


# ------------------------------------------------------------------ the wheel

#: What the source tree holds that a wheel is not built from.
_NOT_BUILT_FROM = shutil.ignore_patterns(".git", ".venv", "build", "*.egg-info", "__pycache__", ".pytest_cache",
                                         ".hypothesis", "tests", "bench", "docs", "firmware")


def _run(argv: list[str | Path], cwd: Path, **kw) -> subprocess.CompletedProcess:
    done = subprocess.run([str(a) for a in argv], cwd=cwd, capture_output=True, text=True, timeout=600, **kw)
    assert done.returncode == 0, f"{argv}\n{done.stdout}\n{done.stderr}"
    return done


@pytest.fixture(scope="module")
def wheel(tmp_path_factory) -> Path:
    """The wheel `pip wheel . --no-deps` builds, from a copy of the source tree (the checkout stays clean)."""
    tmp = tmp_path_factory.mktemp("wheel")
    source = tmp / "source"
    shutil.copytree(ROOT, source, symlinks=True, ignore=_NOT_BUILT_FROM)
    _run([sys.executable, "-m", "pip", "wheel", ".", "--no-deps", "-q", "-w", tmp / "dist"], source)
    (built,) = (tmp / "dist").glob("sculptor-*.whl")
    return built


def test_the_wheel_carries_what_is_read_at_run_time(wheel):
    names = set(zipfile.ZipFile(wheel).namelist())
    assert "sculptor/grammar/sculpt.lark" in names
    assert {f"sculptor/scenarios/{name}.toml" for name in shipped_scenarios()} <= names
    assert "sculptor/record/writer.py" in names  # the recorder starts it as `python -m`


@pytest.mark.slow
def test_an_installed_wheel_simulates_a_copied_file_with_a_shipped_scenario(wheel, tmp_path):
    """Defect 7: the copied test bed found no `single_trigger` (it was looked up beside the file only)."""
    env_dir = tmp_path / "venv"
    venv.create(env_dir, with_pip=False)
    python = env_dir / "bin" / "python"
    # the dependencies come from this environment (no download); sculptor itself only from the wheel
    site = Path(_run([python, "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"], tmp_path).stdout.strip())
    (site / "dependencies.pth").write_text("\n".join(dict.fromkeys(sysconfig.get_paths()[k] for k in ("purelib", "platlib"))) + "\n")
    _run([sys.executable, "-m", "pip", "--python", python, "install", "-q", "--no-deps", "--no-index", wheel], tmp_path)
    where = tmp_path / "elsewhere"
    where.mkdir()
    shutil.copy(ROOT / "examples" / "testbed.sculpt", where / "copied.sculpt")
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    imported = _run([python, "-c", "import sculptor; print(sculptor.__file__)"], where, env=env).stdout
    assert Path(imported.strip()).is_relative_to(env_dir), imported
    done = _run([env_dir / "bin" / "sculptor", "simulate", "copied.sculpt", "--scenario", "single_trigger",
                 "--steps", "50", "--no-log"], where, env=env)
    assert "simulated time" in done.stdout and "nodes / boards" in done.stdout


# ---------------------------------------------------------- the lock file


def _installed_tree(name: str, extras: frozenset[str] = frozenset()) -> set[str]:
    """The normalised names of ``name``'s dependencies as installed here, recursively (markers evaluated)."""
    from importlib.metadata import requires

    from packaging.requirements import Requirement
    from packaging.utils import canonicalize_name

    found: set[str] = set()
    todo = [(name, extras)]
    while todo:
        dist, wanted = todo.pop()
        for text in requires(dist) or ():
            req = Requirement(text)
            if req.marker and not any(req.marker.evaluate({"extra": e}) for e in wanted or {""}):
                continue
            key = canonicalize_name(req.name)
            if key not in found:
                found.add(key)
                todo.append((req.name, frozenset(req.extras)))
    return found


def test_the_constraints_pin_every_dependency_of_the_readme_install():
    """CI installs from constraints.txt; a dependency added without running .ci/lock would float."""
    from packaging.utils import canonicalize_name

    lines = [line for line in (ROOT / "constraints.txt").read_text().splitlines() if line and not line.startswith("#")]
    pinned = {canonicalize_name(line.split("==")[0]) for line in lines if "==" in line}
    assert len(pinned) == len(lines), "every line of constraints.txt pins one version with =="
    missing = _installed_tree("sculptor", frozenset({"test"})) - pinned
    assert not missing, f"not in constraints.txt: {sorted(missing)}; run .ci/lock"
