"""Read the shared protocol vectors in tests/vectors/ (tab-separated text)."""

from __future__ import annotations

from pathlib import Path

VECTORS = Path(__file__).resolve().parents[1] / "vectors"


def rows(name: str) -> list[list[str]]:
    """Non-comment rows of one vector file, split at tabs."""
    lines = (VECTORS / name).read_text().splitlines()
    return [line.split("\t") for line in lines if line and not line.startswith("#")]


def unhex(text: str) -> bytes:
    return b"" if text == "-" else bytes.fromhex(text)
