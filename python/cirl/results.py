"""What the solvers and simulations return: plain, picklable dataclasses of numpy arrays
and the game's own labels (strings, or the user's objects for a game from callables)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Dict, List, Optional

import numpy as np


@dataclass(eq=False)
class Decision:
    """What a policy does at ``(turn, state, belief)``.

    - ``robot_action``: ``a_R* = argmax_a Σ_θ b(θ) Σ_aH π·Q`` (eq. 3; ties go to the
      first action);
    - ``robot_values``: that objective for every robot action, shape ``(A_R,)``, a masked
      array (masked where a plan solution pruned every plan of the action);
    - ``human_policy``: ``π(a_H | θ)`` under ``a_R*``, shape ``(A_H, Θ)``; column θ is a
      distribution, row ``a_H`` the likelihood of eq. 2;
    - ``values``: ``V(θ)``, shape ``(Θ,)``; ``expected``: ``Σ_θ b(θ)·V(θ)``.
    """

    turn: int
    state: Any
    belief: np.ndarray
    robot_action: Any
    robot_values: np.ndarray
    human_policy: np.ndarray
    values: np.ndarray
    expected: float


@dataclass(eq=False)
class Evaluation:
    """The exact expected return: ``values[θ] = E[Σ_t γ^t r_t | θ]``, ``expected =
    Σ_θ b0(θ)·values[θ]``, over ``episodes`` enumerated branches."""

    values: np.ndarray
    expected: float
    episodes: int


@dataclass(eq=False)
class Estimate:
    """A closed-loop Monte Carlo estimate: ``mean`` of the discounted returns (unbiased),
    its ``std_error`` (``sd/√n``, ``None`` below 2 episodes), the mean per objective
    (``None`` for an objective never drawn) and every episode's return."""

    mean: float
    std_error: Optional[float]
    episodes: int
    by_objective: Dict[Any, Optional[float]]
    returns: np.ndarray


@dataclass(eq=False)
class Step:
    """One turn of an episode: the state and belief at its start, both actions, the
    reward for the true objective and the next state."""

    turn: int
    state: Any
    belief: np.ndarray
    robot_action: Any
    human_action: Any
    reward: float
    next_state: Any


@dataclass(eq=False)
class Episode:
    """An episode in the game's labels. ``belief_in_truth`` is the robot's belief in the
    true objective before each turn and at the end (the curve of the paper's Figure 1)."""

    objective: Any
    steps: List[Step] = field(default_factory=list)
    final_state: Any = None
    final_belief: Optional[np.ndarray] = None
    discounted_return: float = 0.0
    probability: float = 1.0
    belief_in_truth: Optional[np.ndarray] = None


@dataclass(eq=False)
class Search:
    """A POMCP search from ``(turn, state)`` (``GenerativeGame.search``): the chosen
    ``robot_action`` (the highest mean return, ties to the first), its mean return
    ``value`` and ``std_error`` (``None`` below 2 returns), and for every robot action at
    the root, in the game's order, its ``visits`` and ``means`` (NaN for an action never
    tried), over ``simulations`` simulations and a tree of ``tree_nodes`` nodes."""

    turn: int
    state: Any
    robot_action: Any
    value: float
    std_error: Optional[float]
    robot_actions: List[Any]
    visits: List[int]
    means: List[float]
    simulations: int
    tree_nodes: int


__all__ = ["Decision", "Evaluation", "Estimate", "Step", "Episode", "Search"]


@dataclass(eq=False)
class PolicyValue:
    """The value of a learned robot policy (:func:`cirl.evaluate_policy`) against the
    simulated human: ``value = Σ_θ b0(θ)·values[θ]`` with ``values[θ] = E[Σ_t γ^t r_t | θ]``,
    exact when ``exact`` (``std_error`` is then ``None``), else the mean discounted return of
    ``episodes`` seeded episodes with its standard error (``values`` is then ``None``);
    ``optimum``, the exact solver's value for the same human model, and ``gap = optimum −
    value`` (``None`` for the uniform human, who has no model to solve)."""

    value: float
    values: Optional[np.ndarray]
    optimum: Optional[float]
    gap: Optional[float]
    exact: bool = True
    std_error: Optional[float] = None
    episodes: Optional[int] = None


@dataclass(eq=False)
class Equilibrium:
    """One equilibrium of eq. 4 at a node (:func:`cirl.equilibria`): the human's policy
    ``policy[a_H, θ] = π(a_H | θ)``, shape ``(A_H, Θ)``, a fixed point of her rule and the
    belief transition; ``values[θ] = V(θ) = Σ_aH π·Q``; ``expected = Σ_θ b(θ)·V(θ)``;
    ``information``, the mutual information ``I(θ; a_H)`` under the belief in bits, at most
    the belief's ``entropy``; ``signalling``, ``"separating"``, ``"pooling"`` or
    ``"partial"``; ``starts``, every start whose run reached it (``"literal"``,
    ``"uniform"``, ``"convention c"``, ``"random k"``), the first one's ``residual``
    ``max |rule(Q(π)) − π|``."""

    expected: float
    values: np.ndarray
    information: float
    entropy: float
    signalling: str
    starts: List[str]
    residual: float
    policy: np.ndarray


@dataclass(eq=False)
class RootEquilibria:
    """The equilibria at the root under one ``robot_action`` (:func:`cirl.equilibria`), in
    the order first reached; ``nonconverged``, the starts whose runs hit the iteration cap;
    ``runs`` starts tried and ``iterations`` evaluations of ``Q(π)`` in all."""

    robot_action: Any
    equilibria: List[Equilibrium]
    nonconverged: List[str]
    runs: int
    iterations: int


@dataclass(eq=False)
class BetaFit:
    """The fit of the literal human's β (:func:`cirl.fit_beta`): the maximum-likelihood
    ``beta`` (``math.inf`` when the rational human explains the data best, 0 when the
    uniform one does) and the 95 % likelihood-ratio interval ``[lower, upper]``,
    ``{β : 2·(ℓ(β̂) − ℓ(β)) ≤ 3.8415}``; ``log_likelihood`` is ``ℓ(β̂)``, beside the uniform
    (β = 0) and rational (β = ∞) humans'; ``steps`` and ``episodes`` of data;
    ``evaluations`` of ℓ; ``profile``, every finite ``(β, ℓ(β))`` computed, shape ``(k, 2)``."""

    beta: float
    lower: float
    upper: float
    log_likelihood: float
    uniform_log_likelihood: float
    rational_log_likelihood: float
    steps: int
    episodes: int
    evaluations: int
    profile: np.ndarray
