"""The exceptions obsblock raises.

Every failure the library can explain is an :class:`ObsblockError`, which is a
``ValueError``: bad input (a node id out of range, an unknown option, a
malformed scenario) and requests that cannot be served. Two subclasses name the
cases a caller may want to handle:

* :class:`InfeasibleError`: no controller of the kind asked for exists (a
  condition of the paper's theorems fails); ``report`` holds the full design
  report with the reason for each approach when one was produced.
* :class:`TooCostlyError`: the request was refused before computing because it
  would cost too much (the message names the estimate and the option that
  raises the limit).

:class:`InternalError` (a ``RuntimeError``) means a bug in obsblock: please
report it with the input.
"""

from __future__ import annotations

import json
from typing import Any, Optional


class ObsblockError(ValueError):
    """A failure obsblock can explain: bad input or a request it cannot serve.

    Attributes:
        kind: ``"bad_input"``, ``"infeasible"`` or ``"too_costly"`` (the
            ``kind`` of ``--json``'s error object).
        hint: what to do about it, or ``None``.
    """

    def __init__(self, message: str, kind: str = "bad_input", hint: Optional[str] = None,
                 report: Optional[str] = None) -> None:
        super().__init__(message if hint is None else f"{message}\nhint: {hint}")
        self.message = message
        self.kind = kind
        self.hint = hint
        self._report_json = report

    @property
    def report(self) -> Optional[dict[str, Any]]:
        """The design report (as :func:`obsblock.design` returns it) when one was
        produced, else ``None``."""
        if self._report_json is None:
            return None
        from ._convert import convert
        return convert(json.loads(self._report_json))


class InfeasibleError(ObsblockError):
    """No controller of the kind asked for exists here; ``report`` says why for
    each approach."""


class TooCostlyError(ObsblockError):
    """Refused before computing: the estimated cost is above the limit."""


class InternalError(RuntimeError):
    """A bug in obsblock (a Rust panic caught at the boundary)."""

    def __init__(self, message: str, kind: str = "internal", hint: Optional[str] = None,
                 report: Optional[str] = None) -> None:
        super().__init__(message)
        self.kind = kind
