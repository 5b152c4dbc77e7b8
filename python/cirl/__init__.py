"""cirl: pragmatic-pedagogic value alignment (Fisac et al.) from Python.

Finite Cooperative Inverse Reinforcement Learning games, solved by the Rust crate
``cirl``: a noisily rational, pedagogic human (``π_H ∝ exp(β·Q)``, eq. 1, at the fixed
point of eq. 4) and a pragmatic robot that updates its belief by Bayes (eq. 2) and acts
rationally on it (eq. 3).

>>> import cirl
>>> game = cirl.Game.builtin("table1")
>>> sol = cirl.solve(game, cirl.Human.pedagogic(5.0))
>>> round(sol.expected, 4)           # Table 1's CIRL cell at β = 5
0.9727
>>> sol.values.shape                 # one value per objective (recipe)
(4,)

Games come from game files (``Game.load``), dicts and JSON, numpy arrays
(``Game.from_arrays``), Python callables (``Game.from_callables``) and the built-in
ChefWorld domains (``Game.builtin``). ``GenerativeGame`` takes the callables of
``Game.from_callables`` and reads them only as far as POMCP searches need, for games too
large to compile. ``solve`` runs every solver of the crate with the
GIL released. Results are numpy arrays and the dataclasses of :mod:`cirl.results`;
errors are the exceptions of :mod:`cirl.errors`.
"""

from __future__ import annotations

from . import errors, results
from ._cirl import GenerativeGame, Game, Human, PomcpRobot, Solution, __version__, equilibria, fit_beta, solve
from .errors import (
    BudgetExceededError,
    CirlError,
    GameError,
    GameFileError,
    InvalidInputError,
    NumericalError,
    ParameterError,
    UnsupportedError,
    ZeroEvidenceError,
)
from .policies import evaluate_policy
from .results import (
    BetaFit,
    Decision,
    Episode,
    Equilibrium,
    Estimate,
    Evaluation,
    PolicyValue,
    RootEquilibria,
    Search,
    Step,
)

__all__ = [
    "Game",
    "GenerativeGame",
    "Human",
    "Solution",
    "PomcpRobot",
    "solve",
    "equilibria",
    "fit_beta",
    "evaluate_policy",
    "errors",
    "results",
    "BetaFit",
    "Decision",
    "Episode",
    "Equilibrium",
    "Estimate",
    "Evaluation",
    "PolicyValue",
    "RootEquilibria",
    "Search",
    "Step",
    "CirlError",
    "InvalidInputError",
    "GameError",
    "GameFileError",
    "ParameterError",
    "ZeroEvidenceError",
    "UnsupportedError",
    "BudgetExceededError",
    "NumericalError",
    "__version__",
]
