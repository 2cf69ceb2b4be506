"""The system programs some tests need, and the Debian packages that bring them (one table).

tests/conftest.py's ``require`` names the packages when a program is missing;
.ci/run installs what ``python3 tests/programs.py`` prints before the tests.
"""

from __future__ import annotations

#: Each program -> the Debian packages that bring it and what it needs to work.
PACKAGES: dict[str, tuple[str, ...]] = {
    "g++": ("g++",),
    "make": ("make",),
    "arm-none-eabi-g++": ("gcc-arm-none-eabi", "libnewlib-arm-none-eabi", "libstdc++-arm-none-eabi-newlib"),
    "dot": ("graphviz",),
}


def packages(programs: tuple[str, ...] | list[str] = tuple(PACKAGES)) -> list[str]:
    """The Debian packages for ``programs`` (default: every one), each once."""
    return list(dict.fromkeys(p for name in programs for p in PACKAGES[name]))


if __name__ == "__main__":
    print(" ".join(packages()))
