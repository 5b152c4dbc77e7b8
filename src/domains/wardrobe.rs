//! Wardrobe, the assistance game of Shah et al.'s code for "Benefits of Assistance over
//! Reward Learning" (2020): a wardrobe that moves only when the human and the robot push it
//! together, to the corner only she knows.

use std::collections::{HashMap, HashSet};
use std::fmt;
use std::sync::Arc;

use crate::game::CirlGame;

/// The side of the grid, the code's default `size`.
const SIZE: u8 = 3;
/// The number of joint value-iteration sweeps of the code's human (`num_iters`, default 30).
const SWEEPS: usize = 30;
/// γ, the code's.
const DISCOUNT: f64 = 0.7;

/// A cell of the 3×3 grid, `x` to the east and `y` to the north, from 0 (the code's
/// `(x, y)`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct GridCell {
    /// The column, west to east.
    pub x: u8,
    /// The row, south to north.
    pub y: u8,
}

impl GridCell {
    /// The cell `(x, y)`.
    pub const fn new(x: u8, y: u8) -> Self {
        Self { x, y }
    }

    /// The next cell in `d`, `None` off the grid.
    fn step(self, d: Direction) -> Option<GridCell> {
        let (dx, dy) = d.delta();
        let x = self.x.checked_add_signed(dx).filter(|&x| x < SIZE)?;
        let y = self.y.checked_add_signed(dy).filter(|&y| y < SIZE)?;
        Some(GridCell { x, y })
    }
}

/// A move of either agent: the code's `Direction` numbers 0 to 3, in their order. There
/// is no staying put; a move off the grid or into the wardrobe leaves the agent where it
/// is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize), serde(rename_all = "kebab-case"))]
pub enum Direction {
    /// `y + 1`.
    North,
    /// `y − 1`.
    South,
    /// `x + 1`.
    East,
    /// `x − 1`.
    West,
}

impl Direction {
    /// The four moves, in the code's order.
    pub const ALL: [Direction; 4] = [Direction::North, Direction::South, Direction::East, Direction::West];

    fn delta(self) -> (i8, i8) {
        match self {
            Direction::North => (0, 1),
            Direction::South => (0, -1),
            Direction::East => (1, 0),
            Direction::West => (-1, 0),
        }
    }
}

/// A state of Wardrobe: where the human, the robot and the wardrobe are. The human and the
/// robot may share a cell; neither can enter the wardrobe's.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct WardrobeState {
    /// The human's cell.
    pub human: GridCell,
    /// The robot's cell.
    pub robot: GridCell,
    /// The wardrobe's cell.
    pub wardrobe: GridCell,
}

impl fmt::Display for GridCell {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "({},{})", self.x, self.y)
    }
}

impl fmt::Display for Direction {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Direction::North => "north",
            Direction::South => "south",
            Direction::East => "east",
            Direction::West => "west",
        })
    }
}

impl fmt::Display for WardrobeState {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "human {}, robot {}, wardrobe {}", self.human, self.robot, self.wardrobe)
    }
}

/// Wardrobe, as `wardrobe.py` of Shah et al.'s code (HumanCompatibleAI/assistance-games,
/// commit 7b59ba1) defines it at its default size 3: γ = 0.7, horizon 9 (`3·size`), θ one
/// of the four corners, uniform, in the code's order (0,0), (0,2), (2,0), (2,2); from the
/// human at (0,0), the robot at (2,0) and the wardrobe at (1,1).
///
/// - Each turn both move north, south, east or west (there is no staying put). A move off
///   the grid or into the wardrobe's cell leaves the mover where it is; the two agents may
///   share a cell.
/// - The wardrobe moves one cell in direction `d` exactly when both push it: both move in
///   `d` from the same cell and land on the wardrobe's, and the cell beyond is on the grid.
///   Then the robot and the human step into the cell it left. (The code moves the wardrobe,
///   then the robot, then the human; with both pushing from one cell no order matters
///   otherwise.)
/// - The wardrobe entering θ's corner pays 1. A wardrobe in a corner cannot be pushed out
///   (no agent can stand beyond it), so the reward comes at most once.
/// - The state is observed.
///
/// The code's human ([`human_policy`](Self::human_policy)) is the code's
/// `human_policy_type={'H': 'optimal', 'R': 'optimal'}`: `_compute_human_policy` of
/// `core/assistance.py` runs 30 sweeps of value iteration on the joint MDP in which θ is
/// known and the two agents' moves are one joint action, numbered `a_H·4 + a_R`:
/// `Q(s, j) = r(s, j) + γ·V(s')`, `V(s) = max_j Q(s, j)` from `V = 0`. Her move is that
/// of the first joint action of greatest `Q` after the 30th sweep (numpy's `argmax`, so a
/// tie goes to her lowest-numbered move, then the robot's), for certain; the robot's move
/// of the turn does not change it. This type runs the same sweeps once, when it is built
/// ([`Wardrobe::new`]), over the states reachable from the start (a closed set, so their
/// values are those of the code's sweeps over all `size⁶ = 729` position triples), in the same
/// floating-point operations, so the policy is the code's to the bit.
///
/// The turn structure is the code's: her move of a step does not read the robot's move,
/// so acting after the robot within cirl's turn changes nothing, and the robot observes
/// `(s', aH)` before its next move in both. The code's reward reads `next_state`, and the
/// transitions are deterministic, so it is a function of `(s, a_H, a_R, θ)` here. The
/// code's value is `Σ_{t<9} γ^t r_t` from `t = 0`, which is cirl's.
///
/// Against the code's human the robot pushes the wardrobe to her corner with her. It
/// learns the corner only from her moves, which follow her own joint plan: the wardrobe
/// reaches (0,0) at turn 8, (0,2) at turn 4 and the two others at turn 6 (the turns of
/// the exact solution's episodes), for an exact value of
/// `(γ⁸ + γ⁴ + 2γ⁶)/4 = 0.1332615025`, which the belief tree of the code's own reduced
/// POMDP gives too (a robot that knew θ would earn `(2γ⁴ + 2γ⁶)/4`).
///
/// # Example
/// ```
/// use cirl::prelude::*;
/// use cirl::domains::{GridCell, Wardrobe};
/// use cirl::human::LiteralHuman;
/// let wardrobe = Wardrobe::new();
/// let game = CompiledGame::new(&wardrobe)?;
/// let her = LiteralHuman::from_policy(&game, false, |_, s, r, th| wardrobe.human_policy(s, r, th))?;
/// let sol = ExactSolver::new(HumanModel::given(her)).solve(&game, Run::default())?;
/// let g = 0.7_f64;
/// assert!((sol.expected_value() - (g.powi(8) + g.powi(4) + 2.0 * g.powi(6)) / 4.0).abs() < 1e-12);
/// let ep = cirl::eval::most_likely_episode(&game, &sol, &GridCell::new(2, 2))?;
/// assert_eq!(ep.final_state.wardrobe, GridCell::new(2, 2));
/// # Ok::<(), cirl::Error>(())
/// ```
#[derive(Clone, PartialEq)]
pub struct Wardrobe {
    /// Her move, by θ (in [`objectives`](CirlGame::objectives)' order) and state, of the
    /// code's joint value iteration.
    human: Arc<[HashMap<WardrobeState, Direction>]>,
}

impl Default for Wardrobe {
    /// [`Wardrobe::new`].
    fn default() -> Self {
        Self::new()
    }
}

impl fmt::Debug for Wardrobe {
    /// `Wardrobe`, without the human's table (the code's, and the same in every value).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("Wardrobe")
    }
}

impl Wardrobe {
    /// The game at the code's size 3, with the code's human computed (30 sweeps of joint
    /// value iteration per corner over the reachable states; a few milliseconds).
    pub fn new() -> Self {
        let states = reachable();
        let human = CORNERS.iter().map(|&corner| joint_human(&states, corner)).collect();
        Self { human }
    }

    /// The code's human: the distribution over [`human_actions`](CirlGame::human_actions)
    /// `(s)` (north, south, east, west) of her move in `s` when she wants the wardrobe in
    /// the corner `theta`, a point mass on the move of the code's joint value iteration
    /// (see [`Wardrobe`]). The robot's move `r` does not change it. A state or corner
    /// outside the game (not reachable from the start, or not a corner) gets the uniform
    /// distribution.
    pub fn human_policy(&self, s: &WardrobeState, _r: &Direction, theta: &GridCell) -> Vec<f64> {
        match self.human_move(s, theta) {
            Some(mv) => Direction::ALL.iter().map(|&d| f64::from(d == mv)).collect(),
            None => vec![0.25; 4],
        }
    }

    /// Her move in `s` for the corner `theta`, as [`human_policy`](Self::human_policy)'s
    /// point mass; `None` outside the game.
    pub fn human_move(&self, s: &WardrobeState, theta: &GridCell) -> Option<Direction> {
        let k = CORNERS.iter().position(|c| c == theta)?;
        self.human[k].get(s).copied()
    }
}

/// θ: the corners, in the code's order.
const CORNERS: [GridCell; 4] = [GridCell::new(0, 0), GridCell::new(0, 2), GridCell::new(2, 0), GridCell::new(2, 2)];

/// The code's transition: the wardrobe moves if both push it, then the robot, then the
/// human (each blocked by the grid's edge and by the wardrobe; the agents may share a cell).
fn next(s: &WardrobeState, h: Direction, r: Direction) -> WardrobeState {
    let mut n = *s;
    if h == r && s.human.step(h) == Some(s.wardrobe) && s.robot.step(r) == Some(s.wardrobe) {
        // The wardrobe is solid: it cannot enter a cell where an agent is.
        if let Some(w) = s.wardrobe.step(h).filter(|&w| w != s.human && w != s.robot) {
            n.wardrobe = w;
        }
    }
    if let Some(c) = n.robot.step(r).filter(|&c| c != n.wardrobe) {
        n.robot = c;
    }
    if let Some(c) = n.human.step(h).filter(|&c| c != n.wardrobe) {
        n.human = c;
    }
    n
}

/// The code's reward: 1 when the wardrobe enters `theta`.
fn pays(s: &WardrobeState, n: &WardrobeState, theta: GridCell) -> f64 {
    f64::from(n.wardrobe == theta && s.wardrobe != theta)
}

/// The states reachable from the start under every pair of moves, in discovery order.
fn reachable() -> Vec<WardrobeState> {
    let start = Wardrobe::start();
    let mut seen = HashSet::from([start]);
    let mut out = vec![start];
    let mut i = 0;
    while i < out.len() {
        let s = out[i];
        i += 1;
        for h in Direction::ALL {
            for r in Direction::ALL {
                let n = next(&s, h, r);
                if seen.insert(n) {
                    out.push(n);
                }
            }
        }
    }
    out
}

/// `_compute_human_policy` with `{'H': 'optimal', 'R': 'optimal'}` for one θ, on `states`
/// (closed under the transition): 30 sweeps of `Q(s, j) = r + γ·V(s')`, `V(s) = max_j Q`,
/// then her part of the first joint action `j = a_H·4 + a_R` of greatest `Q`.
fn joint_human(states: &[WardrobeState], theta: GridCell) -> HashMap<WardrobeState, Direction> {
    let index: HashMap<WardrobeState, usize> = states.iter().enumerate().map(|(i, s)| (*s, i)).collect();
    // The joint action's successor and reward, in the code's joint order.
    let joint: Vec<[(usize, f64); 16]> = states
        .iter()
        .map(|s| {
            std::array::from_fn(|j| {
                let n = next(s, Direction::ALL[j / 4], Direction::ALL[j % 4]);
                (index[&n], pays(s, &n, theta))
            })
        })
        .collect();
    let mut v = vec![0.0; states.len()];
    let mut q = vec![[0.0; 16]; states.len()];
    for _ in 0..SWEEPS {
        // numpy's `(T*R).sum(-1) + tensordot(T, discount * V)`: with one successor of
        // probability 1, `r + (γ·V)[s']`, the same operations.
        let gv: Vec<f64> = v.iter().map(|x| DISCOUNT * x).collect();
        for (qs, row) in q.iter_mut().zip(&joint) {
            for (qj, &(n, r)) in qs.iter_mut().zip(row) {
                *qj = r + gv[n];
            }
        }
        for (vs, qs) in v.iter_mut().zip(&q) {
            *vs = qs.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        }
    }
    states
        .iter()
        .zip(&q)
        .map(|(s, qs)| {
            // numpy's argmax: the first index of the greatest value.
            let best = crate::prob::first_max(qs.iter().copied());
            (*s, Direction::ALL[best / 4])
        })
        .collect()
}

impl Wardrobe {
    fn start() -> WardrobeState {
        WardrobeState { human: GridCell::new(0, 0), robot: GridCell::new(SIZE - 1, 0), wardrobe: GridCell::new(1, 1) }
    }
}

impl CirlGame for Wardrobe {
    type State = WardrobeState;
    type HumanAction = Direction;
    type RobotAction = Direction;
    /// The corner she wants the wardrobe in.
    type Objective = GridCell;
    type Reward = f64;

    fn initial_state(&self) -> WardrobeState {
        Self::start()
    }
    fn objectives(&self) -> Vec<GridCell> {
        CORNERS.to_vec()
    }
    fn prior(&self) -> Vec<f64> {
        vec![0.25; 4]
    }
    fn human_actions(&self, _: &WardrobeState) -> Vec<Direction> {
        Direction::ALL.to_vec()
    }
    fn robot_actions(&self, _: &WardrobeState) -> Vec<Direction> {
        Direction::ALL.to_vec()
    }
    fn transition(&self, s: &WardrobeState, h: &Direction, r: &Direction) -> Vec<(WardrobeState, f64)> {
        vec![(next(s, *h, *r), 1.0)]
    }
    fn reward(&self, s: &WardrobeState, h: &Direction, r: &Direction, theta: &GridCell) -> f64 {
        pays(s, &next(s, *h, *r), *theta)
    }
    fn discount(&self) -> f64 {
        DISCOUNT
    }
    fn horizon(&self) -> Option<usize> {
        Some(3 * SIZE as usize)
    }
}
