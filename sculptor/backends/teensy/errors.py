"""The one exception the hardware side raises for things a user can fix.

It carries a hint so the CLI can say where the problem is and what to do,
instead of showing a traceback.
"""

from __future__ import annotations

from sculptor.errors import UserError


class HardwareError(UserError):
    """A board problem a user can fix: missing, busy, wrong firmware ...

    Parameters
    ----------
    message : str
        What went wrong, naming the board (and port) concerned.
    hint : str
        What to do about it.
    exit_code : int, optional
        :data:`~sculptor.errors.USAGE` when the command line named the board or channel wrongly (else 1).
    """

    def __init__(self, message: str, hint: str = "", exit_code: int | None = None) -> None:
        super().__init__(message, hint, exit_code)

    def __str__(self) -> str:
        return f"{self.message} ({self.hint})" if self.hint else self.message
