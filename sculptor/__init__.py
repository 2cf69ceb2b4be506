"""sculptor: declare, learn and run interactive living sculptures."""

from __future__ import annotations


def __getattr__(name: str) -> str:
    # The version is read from package metadata only when asked for:
    # importlib.metadata costs more than the rest of `sculptor validate`.
    if name == "__version__":
        from importlib.metadata import PackageNotFoundError, version

        try:
            return version("sculptor")
        except PackageNotFoundError:  # a source tree that was never installed
            return "0.0.0+unknown"
    raise AttributeError(f"module 'sculptor' has no attribute {name!r}")
