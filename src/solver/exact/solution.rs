//! The belief-tree solution: solved nodes, their memo, and the policy read from them.

use std::sync::Arc;

use nalgebra::{DMatrix, DVector};

use super::super::{Concept, Termination};
use super::memo::{Key, Memo};
use crate::belief::Belief;
use crate::error::{Error, Result, check_len};
use crate::game::{HumanActionId, NodeId, RobotActionId, StateId, Tables};
use crate::pedagogic::Start;
use crate::robot::{Decision, Policy};

/// One successor of a node under its chosen robot action.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[non_exhaustive]
pub struct Child {
    /// The human action.
    pub human_action: HumanActionId,
    /// Whether some objective in the belief's support takes this action with positive
    /// probability; if not, the robot's belief stays unchanged (an off-path action).
    pub on_path: bool,
    /// The next state.
    pub next_state: StateId,
    /// `T(s' | s, a_H, a_R)`.
    pub probability: f64,
    /// The next node, or `None` at the horizon or a terminal state (value 0).
    pub node: Option<NodeId>,
}

/// A solved node `(t, s, b)`.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[non_exhaustive]
pub struct Node {
    /// The turn `t`, from 0.
    pub turn: usize,
    /// The state `s`.
    pub state: StateId,
    /// The robot's belief `b`: before the last turn, the first belief that reached this
    /// memo key (the one the node's value was computed at); at the last turn, the
    /// posterior its parent's policy gives.
    pub belief: Belief,
    /// The robot's action `a_R*` of eq. 3.
    pub robot_action: RobotActionId,
    /// `Σ_θ b(θ) Σ_aH π·Q` for every robot action, in order.
    pub robot_values: DVector<f64>,
    /// `π(a_H | θ)` under `a_R*`: `|A_H(s)|` rows, `|Θ|` columns (column θ is the policy
    /// of θ).
    pub human_policy: DMatrix<f64>,
    /// `Q(s, b, a_H, a_R*; θ)`, laid out as `human_policy`.
    pub q: DMatrix<f64>,
    /// `V(s, b; θ) = Σ_aH π·Q` under `a_R*`.
    pub value: DVector<f64>,
    /// The start of the selected fixed point under `a_R*` (`None` for the literal model).
    pub start: Option<Start>,
    /// Fixed-point runs at this node (over every robot action and start) that did not
    /// converge.
    pub nonconverged: usize,
    /// Successors under `a_R*`, by human action then next state.
    pub children: Vec<Child>,
}

impl Node {
    /// The node's decision, as a [`Policy`] reports it.
    pub fn decision(&self) -> Decision {
        Decision {
            belief: self.belief.clone(),
            robot_action: self.robot_action,
            robot_values: self.robot_values.iter().map(|&v| Some(v)).collect(),
            human_policy: self.human_policy.clone(),
            values: self.value.clone(),
            expected: self.belief.as_vector().dot(&self.value),
        }
    }
}

/// Work done by a solve.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[non_exhaustive]
pub struct Stats {
    /// Full nodes in the solution ([`TreeSolution::nodes`]): the reachable tree, or every
    /// visited belief under [`NodeStorage::All`](super::NodeStorage::All).
    pub nodes: usize,
    /// Memo entries (beliefs whose value the solve computed and stored) per turn, from
    /// turn 0 to the horizon − 1. The last turn has none: its values are read in closed
    /// form ([`closed_form_evaluations`](Self::closed_form_evaluations)), except the
    /// beliefs recorded under [`NodeStorage::All`](super::NodeStorage::All).
    pub memo_nodes_by_turn: Vec<usize>,
    /// Last-turn values read in closed form, `V(s, b) = v_{a_R*(b)}` over the state's
    /// fixed vectors (one per backup that needed one). A robot action whose stage repeats
    /// an earlier one's, and a human action whose row repeats an earlier one's, share that
    /// one's numbers instead of reading them again; their reads are counted as made.
    pub closed_form_evaluations: u64,
    /// Fixed-point runs (one per memo entry, robot action and start; the last turn's once
    /// per state and robot action; a shared stage's runs are counted).
    pub fixed_point_runs: usize,
    /// Evaluations of `Q(π)` over all runs.
    pub fixed_point_iterations: usize,
    /// Runs that hit the iteration cap.
    pub nonconverged_runs: usize,
    /// Nodes of the solution with at least one run that hit the iteration cap.
    pub nonconverged_nodes: usize,
}

impl Stats {
    /// Memo entries over all turns.
    pub fn memo_nodes(&self) -> usize {
        self.memo_nodes_by_turn.iter().sum()
    }
}

/// The result of [`ExactSolver`](super::ExactSolver): the nodes `(t, s, b)` of the belief
/// tree reachable from the root (or every visited belief's, under
/// [`NodeStorage::All`](super::NodeStorage::All)), keyed on the belief rounded to
/// [`crate::tol::MEMO_ROUNDING`].
///
/// It is a [`Policy`]: the decision at `(t, s, b)` is the node's, for any `b` that rounds
/// to a kept node's key.
///
/// # Example
/// ```
/// use cirl::prelude::*;
/// let game = CompiledGame::new(&CountChefWorld::table1())?;
/// let sol = ExactSolver::new(HumanModel::pedagogic(Rational)).solve(&game, Run::default())?;
/// assert!((sol.expected_value() - 1.0).abs() < 1e-12); // Table 1, CIRL, rational
/// let root = sol.node(sol.root().unwrap())?;
/// assert_eq!((root.turn, sol.horizon()), (0, Some(2)));
/// assert_eq!(sol.stats().nonconverged_nodes, 0);
/// assert_eq!(sol.values().len(), 4);
/// assert_eq!(sol.lookup(0, root.state, &Belief::uniform(4)?)?, sol.root());
/// assert!(sol.lookup(0, cirl::game::StateId::new(1_000_000_000), &Belief::uniform(4)?).is_err());
/// // The solution keeps the reachable nodes; the solve also visited beliefs while it
/// // iterated fixed points, whose values only its memo held.
/// assert_eq!(sol.reachable().len(), sol.nodes().len());
/// assert_eq!(sol.nodes().len(), sol.stats().nodes);
/// assert_eq!(sol.stats().memo_nodes_by_turn, vec![1, 0]); // the root; turn 1 in closed form
/// # Ok::<(), cirl::Error>(())
/// ```
#[derive(Debug, Clone)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize), serde(try_from = "TreeData"))]
pub struct TreeSolution {
    pub(crate) tables: Arc<Tables>,
    pub(crate) nodes: Vec<Node>,
    #[cfg_attr(feature = "serde", serde(skip))]
    pub(crate) memo: Memo,
    pub(crate) root: Option<NodeId>,
    pub(crate) values: DVector<f64>,
    pub(crate) horizon: usize,
    pub(crate) stats: Stats,
    pub(crate) termination: Termination,
}

impl PartialEq for TreeSolution {
    /// Equal tables, nodes, root, values and statistics (the memo follows from the nodes).
    fn eq(&self, other: &Self) -> bool {
        self.tables == other.tables
            && self.nodes == other.nodes
            && self.root == other.root
            && self.values == other.values
            && self.horizon == other.horizon
            && self.stats == other.stats
            && self.termination == other.termination
    }
}

impl TreeSolution {
    /// The root node `(0, s0, b0)`, or `None` if `s0` is terminal.
    pub fn root(&self) -> Option<NodeId> {
        self.root
    }

    /// A node.
    ///
    /// # Errors
    /// [`Error::IdOutOfRange`] if `id` is not a node of this solution.
    pub fn node(&self, id: NodeId) -> Result<&Node> {
        Ok(&self.nodes[crate::error::check_id("node", id.index(), self.nodes.len())?])
    }

    /// Every kept node, breadth first from the root (node 0); a [`NodeId`] indexes it.
    pub fn nodes(&self) -> &[Node] {
        &self.nodes
    }

    /// The node for `(turn, state, belief)` (belief rounded as in the memo), if kept
    /// (`None` at the horizon, which has no nodes).
    ///
    /// # Errors
    /// [`Error::IdOutOfRange`] for a state out of range or a turn past the horizon;
    /// [`Error::LengthMismatch`] for a belief over another number of objectives.
    pub fn lookup(&self, turn: usize, state: StateId, belief: &Belief) -> Result<Option<NodeId>> {
        let nt = self.tables.num_objectives();
        check_len("belief", nt, belief.len())?;
        self.tables.check_state(state)?;
        crate::error::check_id("turn", turn, self.horizon + 1)?;
        Ok(self.lookup_with(turn, state, belief, &mut Vec::new()))
    }

    /// [`lookup`](Self::lookup), `None` where it errs, its key packed into `key` (a buffer
    /// reused from call to call, so that the lookup allocates nothing).
    pub(crate) fn lookup_with(
        &self,
        turn: usize,
        state: StateId,
        belief: &Belief,
        key: &mut Vec<i64>,
    ) -> Option<NodeId> {
        let covered = belief.len() == self.tables.num_objectives() && turn <= self.horizon;
        if !covered || state.index() >= self.tables.num_states() {
            return None;
        }
        Key::pack(turn, state.index(), belief.as_slice(), key);
        self.memo.get(key.as_slice()).copied()
    }

    /// The nodes reachable from the root through [`Node::children`] (every human action
    /// and next state, on or off path), in breadth-first order.
    pub fn reachable(&self) -> Vec<NodeId> {
        let mut seen = vec![false; self.nodes.len()];
        let mut order: Vec<NodeId> = self.root.into_iter().collect();
        if let Some(r) = self.root {
            seen[r.index()] = true;
        }
        let mut i = 0;
        while i < order.len() {
            for c in &self.nodes[order[i].index()].children {
                if let Some(n) = c.node
                    && !seen[n.index()]
                {
                    seen[n.index()] = true;
                    order.push(n);
                }
            }
            i += 1;
        }
        order
    }

    /// Work done.
    pub fn stats(&self) -> &Stats {
        &self.stats
    }

    /// Rebuilds the memo from the nodes' beliefs (each node's key is its own belief's).
    #[cfg(feature = "serde")]
    fn rebuild_memo(nodes: &[Node]) -> Memo {
        nodes
            .iter()
            .enumerate()
            .map(|(i, n)| (Key::new(n.turn, n.state.index(), n.belief.as_slice()), NodeId::new(i)))
            .collect()
    }
}

impl Policy for TreeSolution {
    fn tables(&self) -> &Arc<Tables> {
        &self.tables
    }
    fn horizon(&self) -> Option<usize> {
        Some(self.horizon)
    }
    /// The solved node at `(turn, state, belief)`.
    ///
    /// # Errors
    /// [`Error::LengthMismatch`] for a belief of another length; [`Error::OutsideStateSpace`] for a
    /// terminal or unknown state or a turn at or past the horizon; [`Error::Unknown`] for a
    /// point the solve never reached.
    fn decide(&self, turn: usize, state: StateId, belief: &Belief) -> Result<Decision> {
        self.tables.check_point("decision point", turn, state, belief.as_slice(), Some(self.horizon))?;
        let label = || format!("turn {turn}, {state}, belief {:?}", belief.as_slice());
        let found = self.lookup(turn, state, belief)?;
        let id = found.ok_or_else(|| Error::Unknown { what: "solution node", label: label() })?;
        Ok(self.nodes[id.index()].decision())
    }
}

crate::solver::solution_fields!(TreeSolution, Concept::Equilibrium);

/// The serialized form of a [`TreeSolution`]; deserializing checks every node against the
/// tables and rebuilds the memo from the nodes' beliefs.
#[cfg(feature = "serde")]
#[derive(serde::Deserialize)]
struct TreeData {
    tables: Arc<Tables>,
    nodes: Vec<Node>,
    root: Option<NodeId>,
    values: DVector<f64>,
    horizon: usize,
    stats: Stats,
    termination: Termination,
}

#[cfg(feature = "serde")]
impl TryFrom<TreeData> for TreeSolution {
    type Error = Error;
    fn try_from(d: TreeData) -> Result<Self> {
        let t = &d.tables;
        let (nt, len) = (t.num_objectives(), d.nodes.len());
        let node_id = |id: NodeId| crate::error::check_id("node", id.index(), len);
        for n in &d.nodes {
            let s = t.check_state(n.state)?;
            let (nh, nr) = (t.nh(s), t.nr(s));
            if t.terminal_at(s) || n.turn >= d.horizon {
                return Err(crate::game::outside_point("solution node", n.turn, n.state));
            }
            crate::error::check_id("robot action", n.robot_action.index(), nr)?;
            let shapes = [
                (n.belief.len(), nt),
                (n.value.len(), nt),
                (n.robot_values.len(), nr),
                (n.human_policy.nrows(), nh),
                (n.human_policy.ncols(), nt),
                (n.q.nrows(), nh),
                (n.q.ncols(), nt),
            ];
            if let Some(&(found, expected)) = shapes.iter().find(|(f, e)| f != e) {
                return Err(Error::LengthMismatch { what: "solution node tables", expected, found });
            }
            crate::prob::check_distribution("node belief", None, n.belief.as_slice())?;
            for c in &n.children {
                t.check_state(c.next_state)?;
                crate::error::check_id("human action", c.human_action.index(), nh)?;
                if let Some(id) = c.node {
                    node_id(id)?;
                }
            }
        }
        if let Some(r) = d.root {
            node_id(r)?;
        }
        check_len("solution values", nt, d.values.len())?;
        let memo = Self::rebuild_memo(&d.nodes);
        let TreeData { tables, nodes, root, values, horizon, stats, termination } = d;
        Ok(Self { tables, nodes, memo, root, values, horizon, stats, termination })
    }
}
