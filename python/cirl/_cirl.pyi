"""Type stubs of the extension module ``cirl._cirl`` (see the docstrings there)."""

from typing import Any, Callable, Dict, Hashable, Iterable, List, Mapping, Optional, Sequence, Tuple, Union, final

import numpy as np

from .results import Decision, Episode, Estimate, Evaluation, Search

__version__: str

__all__ = ["Game", "GenerativeGame", "Human", "PomcpRobot", "Solution", "VecEnv", "evaluate_table", "solve", "_restore_game", "_restore_solution", "__version__"]

_Beta = Union[float, str]
_ArrayLike = Any
# The callables of a game of Python functions (Game.from_callables, GenerativeGame).
_Actions = Callable[[Any], Iterable[Any]]
_Transition = Callable[[Any, Any, Any], Union[Iterable[Tuple[Any, float]], Mapping[Any, float]]]
_Reward = Callable[[Any, Any, Any, Any], float]
_Terminal = Callable[[Any], bool]

@final
class Game:
    """A finite CIRL game, compiled once into the crate's dense tables."""

    @staticmethod
    def load(path: str) -> Game: ...
    @staticmethod
    def from_json(text: str, name: str = "<json>") -> Game: ...
    @staticmethod
    def from_dict(data: Mapping[str, Any]) -> Game: ...
    @staticmethod
    def builtin(name: str, **params: Any) -> Game: ...
    @staticmethod
    def from_arrays(
        transition: _ArrayLike,
        reward: _ArrayLike,
        prior: _ArrayLike,
        discount: float = 1.0,
        horizon: Optional[int] = None,
        initial: int = 0,
        terminal: Optional[_ArrayLike] = None,
        states: Optional[Sequence[str]] = None,
        *,
        human_actions: Union[int, Sequence[str]],
        robot_actions: Union[int, Sequence[str]],
        objectives: Optional[Sequence[str]] = None,
    ) -> Game: ...
    @staticmethod
    def from_callables(
        initial_state: Hashable,
        objectives: Sequence[Any],
        prior: Sequence[float],
        human_actions: _Actions,
        robot_actions: _Actions,
        transition: _Transition,
        reward: _Reward,
        discount: float = 1.0,
        horizon: Optional[int] = None,
        is_terminal: Optional[_Terminal] = None,
        *,
        turn: Optional[int] = None,
    ) -> Game: ...
    def with_prior(self, prior: Sequence[float]) -> Game: ...
    @property
    def num_states(self) -> int: ...
    @property
    def objectives(self) -> List[Any]: ...
    @property
    def prior(self) -> np.ndarray: ...
    @property
    def discount(self) -> float: ...
    @property
    def horizon(self) -> Optional[int]: ...
    @property
    def initial_state(self) -> Any: ...
    @property
    def states(self) -> List[Any]: ...
    def human_actions(self, state: Any) -> List[Any]: ...
    def robot_actions(self, state: Any) -> List[Any]: ...
    def is_terminal(self, state: Any) -> bool: ...
    def to_json(self) -> str: ...

@final
class Human:
    """The human model the robot assumes: "pedagogic", "literal" or "irl"."""

    def __new__(
        cls, kind: str = "pedagogic", beta: Optional[_Beta] = None, selection: Optional[str] = None, gamma_h: float = 0.95
    ) -> Human: ...
    @staticmethod
    def pedagogic(beta: _Beta, selection: Optional[str] = None) -> Human: ...
    @staticmethod
    def literal(beta: _Beta) -> Human: ...
    @staticmethod
    def irl(beta: _Beta, gamma_h: float = 0.95) -> Human: ...
    @property
    def kind(self) -> str: ...
    @property
    def beta(self) -> float: ...
    @property
    def selection(self) -> Optional[str]: ...
    @property
    def gamma_h(self) -> float: ...

@final
class Solution:
    """A solved game: the robot's policy (or POMCP's root search) and its values."""

    @property
    def solver(self) -> str: ...
    @property
    def game(self) -> Game: ...
    @property
    def human(self) -> Human: ...
    @property
    def values(self) -> np.ndarray: ...
    @property
    def expected(self) -> float: ...
    @property
    def std_error(self) -> Optional[float]: ...
    @property
    def by_objective(self) -> Dict[Any, Optional[float]]: ...
    @property
    def concept(self) -> str: ...
    @property
    def termination(self) -> str: ...
    @property
    def converged(self) -> bool: ...
    @property
    def nodes(self) -> Optional[int]: ...
    @property
    def robot_action(self) -> Any: ...
    def decide(self, turn: int = 0, state: Any = None, belief: Optional[_ArrayLike] = None) -> Decision: ...
    def evaluate(self, human: Optional[str] = None, beta: Optional[_Beta] = None) -> Evaluation: ...
    def most_likely_episode(self, objective: Any) -> Episode: ...
    def rollout(self, objective: Any, seed: int = 0) -> Episode: ...
    def simulate(self, human: str = "literal", beta: Optional[_Beta] = None, episodes: int = 1000, seed: int = 0) -> Estimate: ...
    def closed_loop(self, objective: Any, human: str = "literal", beta: Optional[_Beta] = None, seed: int = 0) -> Episode: ...
    def to_json(self) -> str: ...

@final
class GenerativeGame:
    """A CIRL game of Python functions, read only as far as POMCP searches need it."""

    def __new__(
        cls,
        initial_state: Hashable,
        objectives: Sequence[Any],
        prior: Sequence[float],
        human_actions: _Actions,
        robot_actions: _Actions,
        transition: _Transition,
        reward: _Reward,
        discount: float = 1.0,
        horizon: Optional[int] = None,
        is_terminal: Optional[_Terminal] = None,
    ) -> GenerativeGame: ...
    def search(
        self,
        human: Human,
        simulations: int = 100000,
        seed: int = 0,
        *,
        state: Optional[Hashable] = None,
        turn: int = 0,
        belief: Optional[Sequence[float]] = None,
        rollout: str = "uniform",
        max_depth: Optional[int] = None,
    ) -> Search: ...
    def closed_loop(
        self,
        human: Human,
        policy: Callable[[int, Any, Any, Any, List[Any]], Sequence[float]],
        objective: Any,
        simulations: int = 2000,
        seed: int = 0,
        *,
        rollout: str = "uniform",
        max_turns: Optional[int] = None,
    ) -> Episode: ...
    @property
    def num_states(self) -> int: ...
    @property
    def num_expanded(self) -> int: ...
    @property
    def num_pairs_read(self) -> int: ...
    @property
    def objectives(self) -> List[Any]: ...
    @property
    def prior(self) -> List[float]: ...

@final
class PomcpRobot:
    """A POMCP robot that plans online at every turn."""

    def __new__(
        cls, game: Game, human: Human, simulations: int = 2000, seed: int = 0, *, reuse_tree: bool = False
    ) -> PomcpRobot: ...
    @property
    def simulations(self) -> int: ...
    @property
    def seed(self) -> int: ...
    @property
    def reuse_tree(self) -> bool: ...
    def simulate(self, human: str = "literal", beta: Optional[_Beta] = None, episodes: int = 100, seed: int = 0) -> Estimate: ...
    def closed_loop(self, objective: Any, human: str = "literal", beta: Optional[_Beta] = None, seed: int = 0) -> Episode: ...

@final
class VecEnv:
    """N copies of a game against a simulated human, stepped in Rust (see cirl.gym)."""

    def __new__(
        cls,
        game: Game,
        human: Union[Human, str, Callable[[int, Any, Any, Any, List[Any]], Sequence[float]]],
        num_envs: int,
        seed: int = 0,
        belief: Optional[Union[Human, str]] = None,
    ) -> VecEnv: ...
    @property
    def num_envs(self) -> int: ...
    @property
    def game(self) -> Game: ...
    @property
    def has_belief(self) -> bool: ...
    @property
    def max_turns(self) -> int: ...
    def robot_actions(self) -> List[str]: ...
    def human_actions(self) -> List[str]: ...
    def objectives(self) -> List[int]: ...
    def objective_labels(self) -> List[Any]: ...
    def set_human_action(self, copy: int, action: int) -> None: ...
    def human_mask(self, copy: int) -> List[bool]: ...
    def reset(
        self,
        states: np.ndarray,
        turns: np.ndarray,
        last_human: np.ndarray,
        rewards: np.ndarray,
        terminated: np.ndarray,
        truncated: np.ndarray,
        masks: np.ndarray,
        beliefs: Optional[np.ndarray] = None,
        seed: Optional[int] = None,
    ) -> None: ...
    def step(
        self,
        actions: np.ndarray,
        states: np.ndarray,
        turns: np.ndarray,
        last_human: np.ndarray,
        rewards: np.ndarray,
        terminated: np.ndarray,
        truncated: np.ndarray,
        masks: np.ndarray,
        beliefs: Optional[np.ndarray] = None,
    ) -> None: ...

def solve(
    game: Game,
    human: Human,
    solver: str = "tree",
    *,
    resolution: Optional[int] = None,
    points: Optional[int] = None,
    simulations: int = 100000,
    seed: int = 0,
    memo_belief: str = "first",
    progress: Optional[Callable[[Dict[str, Any]], None]] = None,
) -> Solution: ...
def evaluate_table(game: Game, table: np.ndarray, human: Union[Human, str]) -> Tuple[float, List[float], Optional[float]]: ...
def _restore_game(text: str, labels: Optional[Tuple[Any, ...]] = None) -> Game: ...
def _restore_solution(game: Game, human: Human, solver: str, text: str) -> Solution: ...
