"""Watching what the engine computes on its way, without changing it."""

from __future__ import annotations

from typing import Any


def record_results(monkeypatch, module: Any, name: str) -> list:
    """Replace ``module.name`` by a function that calls it and keeps each result; the list of results."""
    results: list = []
    real = getattr(module, name)

    def recorded(*args, **kwargs):
        result = real(*args, **kwargs)
        results.append(result)
        return result

    monkeypatch.setattr(module, name, recorded)
    return results
