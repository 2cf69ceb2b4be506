"""Saving and restoring a driver bank as plain data (JSON meta + numpy arrays, never pickle)."""

from __future__ import annotations

from typing import Any, ClassVar, TypeVar

import numpy as np

B = TypeVar("B", bound="BankState")


class BankState:
    """Mixin: a bank names its constructor arrays and its state arrays; this saves and loads both.

    A subclass sets ``KIND``, ``PARAMS`` (constructor keyword arguments kept
    as attributes of the same name) and ``STATE`` (learned/running state
    kept as attributes with a trailing underscore, scikit-learn style).
    """

    KIND: ClassVar[str]
    PARAMS: ClassVar[tuple[str, ...]]
    STATE: ClassVar[tuple[str, ...]]
    VERSION: ClassVar[int] = 1

    def get_state(self) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
        """``(meta, arrays)``: meta is JSON-able, arrays hold parameters and state."""
        arrays = {name: np.array(getattr(self, name)) for name in self.PARAMS}
        arrays.update({name: np.array(getattr(self, name)) for name in self.STATE})
        meta: dict[str, Any] = {"kind": self.KIND, "version": self.VERSION, "size": len(self)}
        return meta, arrays

    @classmethod
    def from_state(cls: type[B], meta: dict[str, Any], arrays: dict[str, np.ndarray]) -> B:
        """Rebuild a bank saved by :meth:`get_state`; it continues bit-for-bit.

        Raises
        ------
        ValueError
            When the data was saved by another kind of bank or version, or lacks an array.
        """
        if meta.get("kind") != cls.KIND or meta.get("version") != cls.VERSION:
            raise ValueError(
                f"state of kind {meta.get('kind')!r} version {meta.get('version')!r} cannot be loaded "
                f"as {cls.KIND!r} version {cls.VERSION}"
            )
        missing = [n for n in cls.PARAMS + cls.STATE if n not in arrays]
        if missing:
            raise ValueError(f"{cls.KIND} state lacks the arrays {', '.join(missing)}")
        bank = cls(**{name: arrays[name] for name in cls.PARAMS})
        for name in cls.STATE:
            value = np.array(arrays[name], dtype=getattr(bank, name).dtype)
            if value.shape != getattr(bank, name).shape:
                raise ValueError(f"{cls.KIND} state array {name!r} has shape {value.shape}")
            getattr(bank, name)[...] = value
        return bank

    def __len__(self) -> int:
        return len(getattr(self, self.STATE[0]))


class SingleDriver:
    """A driver of one element: its bank's maths, with a flat dict of floats as state.

    A subclass names its ``BANK`` class and builds ``self._bank`` (size 1) in
    ``__init__``.
    """

    BANK: ClassVar[type[BankState]]
    _bank: Any

    @property
    def level(self) -> float:
        """The current output level."""
        return float(self._bank.levels_[0])

    def step(self, target: float, dt: float) -> float:
        """Advance by `dt` seconds toward `target`; returns the new output level."""
        return float(self._bank.step([target], dt)[0])

    def get_state(self) -> dict[str, float]:
        """Parameters and running state as plain JSON-able floats."""
        _, arrays = self._bank.get_state()
        return {name: float(np.ravel(arr)[0]) for name, arr in arrays.items()}

    @classmethod
    def from_state(cls, state: dict[str, float]) -> Any:
        """Rebuild from :meth:`get_state` output; the driver continues bit-for-bit.

        Raises
        ------
        ValueError
            When a parameter or state value is missing.
        """
        names = cls.BANK.PARAMS + cls.BANK.STATE
        missing = [n for n in names if n not in state]
        if missing:
            raise ValueError(f"{cls.__name__} state lacks {', '.join(missing)}")
        driver = cls.__new__(cls)
        meta = {"kind": cls.BANK.KIND, "version": cls.BANK.VERSION, "size": 1}
        driver._bank = cls.BANK.from_state(meta, {n: np.array([float(state[n])]) for n in names})
        return driver
