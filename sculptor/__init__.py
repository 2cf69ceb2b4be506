"""sculptor: declare, learn and run interactive living sculptures."""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("sculptor")
except PackageNotFoundError:  # running from a source tree without install
    __version__ = "0.0.0+unknown"
