"""The analysis' one error for a request the log cannot answer."""

from sculptor.errors import UserError


class AnalysisError(UserError, ValueError):
    """A request the log cannot answer (no such window, node or positions ...); says what to change."""
