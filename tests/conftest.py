"""What every test may use: :func:`require`, the one way a test says it needs a system program.

On a fresh machine without a toolchain the README's test command still
passes: a test that needs a program that is missing is skipped with a
one-line reason naming the Debian package to install. CI (.ci/run) installs
them all and sets ``SCULPTOR_REQUIRE_ALL=1``, which turns each such skip into
a failure, so a green CI run has run every test.
"""

from __future__ import annotations

import os
import shutil

import pytest

from tests.programs import packages

#: Set to 1 (CI does), a missing program fails the test instead of skipping it.
REQUIRE_ALL = "SCULPTOR_REQUIRE_ALL"


def require(*programs: str) -> None:
    """Skip the calling test or fixture unless every one of ``programs`` is on PATH (fail it under CI).

    Each program must be in tests/programs.py's table, which names its packages.
    """
    missing = [name for name in programs if shutil.which(name) is None]
    if not missing:
        return
    reason = f"needs {', '.join(missing)}: apt-get install {' '.join(packages(missing))}"
    if os.environ.get(REQUIRE_ALL) == "1":
        pytest.fail(f"{reason} ({REQUIRE_ALL}=1 allows no skip)", pytrace=False)
    pytest.skip(reason)
