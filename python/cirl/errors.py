"""The exceptions of ``cirl``: the Rust crate's typed errors, with the same messages.

Every exception carries ``kind`` (the crate's error variant, for instance
``"NotADistribution"``) and ``details`` (its structured fields, for instance
``{"what": "prior", "sum": 1.1, ...}``). Bad input raises a subclass of both
:class:`CirlError` and :class:`ValueError`::

    CirlError
    ├── InvalidInputError (ValueError)   an id, a label or a game that does not fit
    │   ├── GameError                    sets, tables, distributions, a missing horizon
    │   │   └── GameFileError            a game file: .file .line .column .path
    │   ├── ParameterError               β, γ, γ_H, a solver's settings, an array's shape
    │   ├── ZeroEvidenceError            a belief update from an impossible action
    │   ├── UnsupportedError             a combination a solver does not take
    │   └── BudgetExceededError          work or memory past the crate's limits
    └── NumericalError (ArithmeticError) a value that overflowed, a fixed point that
                                         did not converge under strict options

An exception raised by a callable of :meth:`cirl.Game.from_callables` propagates
unchanged.
"""

from __future__ import annotations

from typing import Any, Dict, Optional, Tuple, Type


class CirlError(Exception):
    """Every error of ``cirl``."""

    kind: str
    details: Dict[str, Any]

    def __init__(self, message: str, kind: str = "Other", details: Optional[Dict[str, Any]] = None) -> None:
        super().__init__(message)
        self.kind = kind
        self.details = dict(details or {})

    def __reduce__(self) -> Tuple[Type[CirlError], Tuple[str, str, Dict[str, Any]]]:
        # picklable across processes (Ray), with kind and details
        return (type(self), (str(self), self.kind, self.details))


class InvalidInputError(CirlError, ValueError):
    """Input that does not fit: an unknown label, an id out of range, a wrong game."""


class GameError(InvalidInputError):
    """A game that is not a finite CIRL game: an empty set, a row that is not a
    distribution, a negative or NaN probability, a non-finite reward, γ = 1 without a
    horizon, a prior that is not a distribution. (γ ∉ [0, 1] is a ParameterError.)"""


class GameFileError(GameError):
    """A game file or JSON text that is not a ``cirl-game/2`` (or ``cirl-game/1``) game. ``details`` has
    ``file``, ``line``, ``column``, ``path`` (the JSON path) and ``reason``."""

    @property
    def file(self) -> Optional[str]:
        return self.details.get("file")

    @property
    def line(self) -> Optional[int]:
        return self.details.get("line")

    @property
    def column(self) -> Optional[int]:
        return self.details.get("column")

    @property
    def path(self) -> Optional[str]:
        return self.details.get("path")


class ParameterError(InvalidInputError):
    """A parameter out of range (β ≤ 0, γ ∉ [0, 1], γ_H ∉ (0, 1), a resolution of 0, …), an
    unknown name (solver, human model, selection, built-in) or an array of the wrong
    shape."""


class ZeroEvidenceError(InvalidInputError):
    """A belief update from an action that no objective in the belief's support takes."""


class UnsupportedError(InvalidInputError):
    """A combination the solver does not take (for instance POMCP with the IRL baseline)."""


class BudgetExceededError(InvalidInputError):
    """Work or memory past the crate's limits (``docs/limits.md``), or more reachable
    states than the compile allows."""


class NumericalError(CirlError, ArithmeticError):
    """A value that is not finite, or a fixed point that did not converge under strict
    options."""


__all__ = [
    "CirlError",
    "InvalidInputError",
    "GameError",
    "GameFileError",
    "ParameterError",
    "ZeroEvidenceError",
    "UnsupportedError",
    "BudgetExceededError",
    "NumericalError",
]
