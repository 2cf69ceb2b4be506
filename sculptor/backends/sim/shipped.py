"""Scenarios by name: the shipped ones travel inside the package, so a name works from any folder.

The shipped scenario files are package data (``sculptor/scenarios/``, a link
to ``examples/scenarios/`` in a checkout, as the grammar is). A name given to
``--scenario`` is looked up in this order, the first file found wins:

1. the name as a path (``my/own.toml``), relative to the working folder;
2. beside the ``.sculpt`` file: ``scenarios/NAME.toml``, then ``NAME.toml``,
   so a project's own scenario of a shipped name takes precedence;
3. the shipped scenarios: ``NAME.toml`` in the package.
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path

from sculptor.errors import UsageError

SUFFIX = ".toml"


class ScenarioNotFound(UsageError):
    """``--scenario`` names no file and no shipped scenario (exit 2: the command line is wrong)."""


def _shipped_folder() -> Path:
    """The package's scenario folder (sculptor is installed as files, never zipped: a plain path)."""
    return Path(str(resources.files("sculptor") / "scenarios"))


def shipped_scenarios() -> list[str]:
    """The names of the shipped scenarios, sorted."""
    return sorted(f.stem for f in _shipped_folder().glob(f"*{SUFFIX}"))


def find_scenario(name: str, beside: str | Path | None = None) -> Path:
    """The scenario file that ``name`` means, by the order in this module's docstring.

    Parameters
    ----------
    name
        A path, or a scenario's name (with or without ``.toml``).
    beside
        The ``.sculpt`` file the scenario is for; its folder is searched before the shipped scenarios.

    Raises
    ------
    ScenarioNotFound
        Naming every place searched and the shipped scenarios.
    """
    stem = name.removesuffix(SUFFIX)
    places = [Path(name)]
    if beside is not None:
        folder = Path(beside).parent
        places += [folder / "scenarios" / f"{stem}{SUFFIX}", folder / f"{stem}{SUFFIX}"]
    for place in places:
        if place.is_file():
            return place
    shipped = _shipped_folder() / f"{stem}{SUFFIX}"
    if shipped.is_file():
        return shipped
    raise ScenarioNotFound(
        f"no scenario {name!r}: no such file in {', '.join(map(str, places))}, and no shipped scenario of that name",
        f"shipped scenarios: {', '.join(shipped_scenarios())}; or give the path of a scenario .toml file",
    )
