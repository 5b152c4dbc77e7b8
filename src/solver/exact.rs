//! The exact finite-horizon solver: backward induction over reachable beliefs.

use nalgebra::{DMatrix, DVector};

use super::memo::{Key, Memo};
use crate::belief;
use crate::error::{Error, Result};
use crate::game::{CirlGame, CompiledGame, Tables};
use crate::human::{LiteralHuman, Rationality};
use crate::pedagogic::{Backup, FixedPointOptions, Selection, Start};

/// How the robot models the human, and so how it reads her actions.
///
/// # Example
/// ```
/// assert_ne!(cirl::solver::HumanModel::Pedagogic, cirl::solver::HumanModel::Literal);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum HumanModel {
    /// The pragmatic-pedagogic equilibrium (eq. 4): the human's policy is a fixed point
    /// of the Boltzmann rule and the belief transition, chosen by a [`Selection`].
    Pedagogic,
    /// The "standard IRL" baseline: the human follows the literal policy `π_lit`
    /// ([`LiteralHuman`]) and the robot uses it as a fixed likelihood, still planning in
    /// belief space.
    Literal,
}

/// The index of a [`Node`] in a [`Solution`].
pub type NodeId = usize;

/// One successor of a node under its chosen robot action.
///
/// # Example
/// See [`Solution`].
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct Child {
    /// The human action (index into `A_H(s)`).
    pub human_action: usize,
    /// Whether some objective in the belief's support takes this action with positive
    /// probability; if not, the robot's belief stays unchanged (an off-path action).
    pub on_path: bool,
    /// The next state.
    pub next_state: usize,
    /// `T(s' | s, a_H, a_R)`.
    pub probability: f64,
    /// The next node, or `None` at the horizon or a terminal state (value 0).
    pub node: Option<NodeId>,
}

/// A solved node `(t, s, b)`.
///
/// # Example
/// See [`Solution`].
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct Node {
    /// The turn `t`, from 0.
    pub turn: usize,
    /// The state `s`.
    pub state: usize,
    /// The robot's belief `b` (the first belief that reached this memo key).
    pub belief: DVector<f64>,
    /// The robot's action `a_R*` of eq. 3 (index into `A_R(s)`).
    pub robot_action: usize,
    /// `Σ_θ b(θ) Σ_aH π·Q` for every robot action, in order.
    pub robot_values: Vec<f64>,
    /// `π(a_H | θ)` under `a_R*`: `|Θ|` rows, `|A_H(s)|` columns.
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

/// Work done by a solve.
///
/// # Example
/// See [`Solution`].
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
#[non_exhaustive]
pub struct Stats {
    /// Nodes solved (memo entries), including those only visited while iterating a
    /// fixed point.
    pub nodes: usize,
    /// Fixed-point runs (one per node, robot action and start).
    pub fixed_point_runs: usize,
    /// Evaluations of `Q(π)` over all runs.
    pub fixed_point_iterations: usize,
    /// Runs that hit the iteration cap.
    pub nonconverged_runs: usize,
    /// Nodes with at least one run that hit the iteration cap.
    pub nonconverged_nodes: usize,
}

/// The result of [`ExactSolver::solve`].
///
/// # Example
/// ```
/// use cirl::{domains::CountChefWorld, game::CompiledGame, human::Rationality, solver::ExactSolver};
/// let game = CompiledGame::new(&CountChefWorld::table1()).unwrap();
/// let sol = ExactSolver::pedagogic(Rationality::rational()).solve(&game).unwrap();
/// assert!((sol.expected_value() - 1.0).abs() < 1e-12); // Table 1, CIRL, rational
/// let root = sol.node(sol.root().unwrap());
/// assert_eq!((root.turn, sol.horizon()), (0, 2));
/// assert_eq!(sol.stats().nonconverged_nodes, 0);
/// assert_eq!(sol.values().len(), 4);
/// assert_eq!(sol.prior().as_slice(), &[0.25; 4]);
/// assert_eq!(sol.lookup(0, root.state, &[0.25; 4]), sol.root());
/// // Every reachable node is a solved node; the memo also holds beliefs visited while
/// // iterating fixed points.
/// assert!(sol.reachable().len() <= sol.nodes().len());
/// assert_eq!(sol.nodes().len(), sol.stats().nodes);
/// ```
#[derive(Debug, Clone)]
pub struct Solution {
    nodes: Vec<Node>,
    memo: Memo,
    root: Option<NodeId>,
    prior: DVector<f64>,
    values: DVector<f64>,
    horizon: usize,
    stats: Stats,
}

impl Solution {
    /// The root node `(0, s0, b0)`, or `None` if `s0` is terminal.
    ///
    /// # Example
    /// See [`Solution`], whose example uses it.
    pub fn root(&self) -> Option<NodeId> {
        self.root
    }
    /// A node.
    ///
    /// # Panics
    /// If `id` is not a node of this solution (ids come from [`root`](Self::root),
    /// [`lookup`](Self::lookup), [`reachable`](Self::reachable) and [`Child::node`]).
    ///
    /// # Example
    /// See [`Solution`], whose example uses it.
    pub fn node(&self, id: NodeId) -> &Node {
        &self.nodes[id]
    }
    /// Every solved node, in the order they were completed.
    ///
    /// # Example
    /// See [`Solution`], whose example uses it.
    pub fn nodes(&self) -> &[Node] {
        &self.nodes
    }
    /// The node for `(turn, state, belief)` (belief rounded as in the memo), if solved.
    ///
    /// # Example
    /// See [`Solution`], whose example uses it.
    pub fn lookup(&self, turn: usize, state: usize, belief: &[f64]) -> Option<NodeId> {
        self.memo.get(&Key::new(turn, state, belief)).copied()
    }
    /// The nodes reachable from the root through [`Node::children`] (every human action
    /// and next state, on or off path), in breadth-first order.
    ///
    /// # Example
    /// See [`Solution`], whose example uses it.
    pub fn reachable(&self) -> Vec<NodeId> {
        let mut seen = vec![false; self.nodes.len()];
        let mut order: Vec<NodeId> = self.root.into_iter().collect();
        if let Some(r) = self.root {
            seen[r] = true;
        }
        let mut i = 0;
        while i < order.len() {
            for c in &self.nodes[order[i]].children {
                if let Some(n) = c.node
                    && !seen[n]
                {
                    seen[n] = true;
                    order.push(n);
                }
            }
            i += 1;
        }
        order
    }
    /// `V(s0, b0; θ)` for every objective.
    ///
    /// # Example
    /// See [`Solution`], whose example uses it.
    pub fn values(&self) -> &DVector<f64> {
        &self.values
    }
    /// `Σ_θ b0(θ)·V(s0, b0; θ)`.
    ///
    /// # Example
    /// See [`Solution`], whose example uses it.
    pub fn expected_value(&self) -> f64 {
        self.prior.dot(&self.values)
    }
    /// The prior `b0` the game was solved with.
    ///
    /// # Example
    /// See [`Solution`], whose example uses it.
    pub fn prior(&self) -> &DVector<f64> {
        &self.prior
    }
    /// The horizon solved for.
    ///
    /// # Example
    /// See [`Solution`], whose example uses it.
    pub fn horizon(&self) -> usize {
        self.horizon
    }
    /// Work done.
    ///
    /// # Example
    /// See [`Solution`], whose example uses it.
    pub fn stats(&self) -> Stats {
        self.stats
    }
}

/// Exact finite-horizon solver: backward induction over the beliefs reachable from
/// `(s0, b0)`, memoised on `(t, s, b rounded to 1e-10)`.
///
/// At every node it backs up each robot action with the human model (the pedagogic
/// fixed point of eq. 4 with a [`Selection`], or the literal policy), picks `a_R*` by
/// eq. 3 with the first-action tie rule, and records the belief, the human policy, Q and
/// the value per θ. `V_t = 0` at the horizon and in terminal states.
///
/// # Example
/// ```
/// use cirl::{domains::CountChefWorld, game::CompiledGame, human::Rationality, solver::ExactSolver};
/// let game = CompiledGame::new(&CountChefWorld::table1()).unwrap();
/// let beta = Rationality::boltzmann(5.0).unwrap();
/// let cirl = ExactSolver::pedagogic(beta).solve(&game).unwrap();
/// assert!((cirl.expected_value() - 0.9727).abs() < 5e-5); // Table 1 of the paper
/// let irl = ExactSolver::literal(Rationality::rational()).solve(&game).unwrap();
/// assert!((irl.expected_value() - 0.7083).abs() < 5e-5);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExactSolver {
    model: HumanModel,
    rationality: Rationality,
    selection: Selection,
    options: FixedPointOptions,
}

impl ExactSolver {
    /// The pragmatic robot with a pedagogic human of rationality β, default selection.
    ///
    /// # Example
    /// ```
    /// use cirl::{human::Rationality, solver::{ExactSolver, HumanModel}};
    /// assert_eq!(ExactSolver::pedagogic(Rationality::rational()).model(), HumanModel::Pedagogic);
    /// ```
    pub fn pedagogic(rationality: Rationality) -> Self {
        Self::new(HumanModel::Pedagogic, rationality)
    }
    /// The literal ("standard IRL") baseline with rationality β.
    ///
    /// # Example
    /// ```
    /// use cirl::{human::Rationality, solver::{ExactSolver, HumanModel}};
    /// assert_eq!(ExactSolver::literal(Rationality::rational()).model(), HumanModel::Literal);
    /// ```
    pub fn literal(rationality: Rationality) -> Self {
        Self::new(HumanModel::Literal, rationality)
    }
    /// A solver for `model` with rationality β.
    ///
    /// # Example
    /// ```
    /// use cirl::{human::Rationality, solver::{ExactSolver, HumanModel}};
    /// let s = ExactSolver::new(HumanModel::Literal, Rationality::boltzmann(2.0).unwrap());
    /// assert_eq!(s.model(), HumanModel::Literal);
    /// ```
    pub fn new(model: HumanModel, rationality: Rationality) -> Self {
        Self { model, rationality, selection: Selection::default(), options: FixedPointOptions::default() }
    }
    /// The same solver with another equilibrium selection (pedagogic model only).
    ///
    /// # Example
    /// ```
    /// use cirl::{domains::CountChefWorld, game::CompiledGame, human::Rationality, pedagogic::Selection, solver::ExactSolver};
    /// let game = CompiledGame::new(&CountChefWorld::table1()).unwrap();
    /// let s = ExactSolver::pedagogic(Rationality::boltzmann(2.5).unwrap()).with_selection(Selection::LiteralStart);
    /// assert!((s.solve(&game).unwrap().expected_value() - 0.6954).abs() < 5e-5); // semantics.md
    /// ```
    pub fn with_selection(mut self, selection: Selection) -> Self {
        self.selection = selection;
        self
    }
    /// The same solver with other fixed-point settings.
    ///
    /// # Errors
    /// As [`Backup::with_options`].
    ///
    /// # Example
    /// ```
    /// use cirl::{human::Rationality, pedagogic::FixedPointOptions, solver::ExactSolver};
    /// let s = ExactSolver::pedagogic(Rationality::rational());
    /// assert!(s.with_fixed_point(FixedPointOptions { tolerance: 1e-10, max_iterations: 50 }).is_ok());
    /// assert!(s.with_fixed_point(FixedPointOptions { tolerance: 1e-10, max_iterations: 0 }).is_err());
    /// ```
    pub fn with_fixed_point(mut self, options: FixedPointOptions) -> Result<Self> {
        Backup::new(self.rationality, 1.0)?.with_options(options)?;
        self.options = options;
        Ok(self)
    }
    /// The human model.
    ///
    /// # Example
    /// ```
    /// use cirl::{human::Rationality, solver::{ExactSolver, HumanModel}};
    /// assert_eq!(ExactSolver::pedagogic(Rationality::rational()).model(), HumanModel::Pedagogic);
    /// ```
    pub fn model(&self) -> HumanModel {
        self.model
    }

    /// Solves a compiled game.
    ///
    /// # Errors
    /// [`Error::MissingHorizon`] if the game has no horizon (the exact solver is
    /// finite-horizon).
    ///
    /// # Example
    /// ```
    /// use cirl::{domains::ChefWorld, game::CompiledGame, human::Rationality, solver::ExactSolver};
    /// let game = CompiledGame::new(&ChefWorld::paper().with_horizon(2).unwrap()).unwrap();
    /// let sol = ExactSolver::pedagogic(Rationality::boltzmann(5.0).unwrap()).solve(&game).unwrap();
    /// // Two turns are too few for soup (it needs three) but enough for salad.
    /// assert_eq!(sol.values()[0], 0.0);
    /// assert!(sol.values()[1] > 0.5);
    /// ```
    pub fn solve<G: CirlGame>(&self, game: &CompiledGame<G>) -> Result<Solution> {
        self.solve_tables(game.tables())
    }

    /// Solves a game given as [`Tables`].
    ///
    /// # Errors
    /// As [`solve`](Self::solve).
    ///
    /// # Example
    /// ```
    /// use cirl::{domains::CountChefWorld, game::CompiledGame, human::Rationality, solver::ExactSolver};
    /// let t = CompiledGame::new(&CountChefWorld::table1()).unwrap().tables().with_prior(vec![1.0, 0.0, 0.0, 0.0]).unwrap();
    /// let sol = ExactSolver::pedagogic(Rationality::rational()).solve_tables(&t).unwrap();
    /// assert_eq!(sol.expected_value(), 1.0); // a robot that knows θ
    /// ```
    pub fn solve_tables(&self, tables: &Tables) -> Result<Solution> {
        let horizon = tables.horizon().ok_or(Error::MissingHorizon { discount: tables.discount() })?;
        let needs_literal = self.model == HumanModel::Literal || self.selection != Selection::UniformStart;
        let literal = if needs_literal { Some(LiteralHuman::new(tables, self.rationality)?) } else { None };
        let backup = Backup::new(self.rationality, tables.discount())?
            .with_selection(self.selection)
            .with_options(self.options)?;
        let mut ctx = Ctx {
            tables,
            literal: literal.as_ref(),
            backup,
            model: self.model,
            horizon,
            nodes: Vec::new(),
            memo: Memo::default(),
            stats: Stats::default(),
        };
        let s0 = tables.initial_state();
        let root = (!tables.is_terminal(s0)).then(|| ctx.node(0, s0, tables.prior()));
        let nt = tables.num_objectives();
        let values = root.map_or_else(|| DVector::zeros(nt), |r| ctx.nodes[r].value.clone());
        ctx.stats.nodes = ctx.nodes.len();
        ctx.stats.nonconverged_nodes = ctx.nodes.iter().filter(|n| n.nonconverged > 0).count();
        Ok(Solution {
            nodes: ctx.nodes,
            memo: ctx.memo,
            root,
            prior: DVector::from_column_slice(tables.prior()),
            values,
            horizon,
            stats: ctx.stats,
        })
    }
}

struct Ctx<'a> {
    tables: &'a Tables,
    literal: Option<&'a LiteralHuman>,
    backup: Backup,
    model: HumanModel,
    horizon: usize,
    nodes: Vec<Node>,
    memo: Memo,
    stats: Stats,
}

impl Ctx<'_> {
    /// Solves (or recalls) the node `(t, s, b)`; `s` is not terminal and `t < horizon`.
    fn node(&mut self, t: usize, s: usize, b: &[f64]) -> NodeId {
        let key = Key::new(t, s, b);
        if let Some(&id) = self.memo.get(&key) {
            return id;
        }
        let (tables, literal, backup, model) = (self.tables, self.literal, self.backup, self.model);
        let nt = tables.num_objectives();
        let nh = tables.num_human_actions(s);
        let nb = super::node_backup(tables, &backup, model, literal, t, s, b, |r, h, post, out| {
            self.continuation(t, s, r, h, post, out)
        });
        let (runs, iterations, nonconverged) = nb.counts;
        self.stats.fixed_point_runs += runs;
        self.stats.fixed_point_iterations += iterations;
        self.stats.nonconverged_runs += nonconverged;
        let (robot_action, robot_values, fp) = (nb.robot_action, nb.robot_values, nb.fixed_point);
        let children = self.children(t, s, robot_action, b, &fp.policy);
        let node = Node {
            turn: t,
            state: s,
            belief: DVector::from_column_slice(b),
            robot_action,
            robot_values,
            human_policy: DMatrix::from_column_slice(nt, nh, &fp.policy),
            q: DMatrix::from_column_slice(nt, nh, &fp.q),
            value: DVector::from_vec(fp.value),
            start: (model == HumanModel::Pedagogic).then_some(fp.start),
            nonconverged,
            children,
        };
        self.nodes.push(node);
        let id = self.nodes.len() - 1;
        self.memo.insert(key, id);
        id
    }

    /// `out[θ] = Σ_s' T(s' | s, h, r)·V_{t+1}(s', b')[θ]`.
    fn continuation(&mut self, t: usize, s: usize, r: usize, h: usize, post: &[f64], out: &mut [f64]) {
        out.fill(0.0);
        if t + 1 >= self.horizon {
            return;
        }
        let tables = self.tables;
        let (next, prob) = tables.transition(s, crate::game::ActionPair { robot: r, human: h });
        for (&sn, &p) in next.iter().zip(prob) {
            if tables.is_terminal(sn) {
                continue;
            }
            let id = self.node(t + 1, sn, post);
            for (o, v) in out.iter_mut().zip(self.nodes[id].value.iter()) {
                *o += p * v;
            }
        }
    }

    /// The successors under `(r, π)`: the same belief transitions and memo keys as the
    /// last evaluation of `Q(π)`, so every node is already solved.
    fn children(&mut self, t: usize, s: usize, r: usize, b: &[f64], policy: &[f64]) -> Vec<Child> {
        let tables = self.tables;
        let nt = tables.num_objectives();
        let mut post = vec![0.0; nt];
        let mut out = Vec::new();
        for h in 0..tables.num_human_actions(s) {
            let lik = &policy[h * nt..(h + 1) * nt];
            let on_path = belief::transition_into(b, |k| lik[k], &mut post);
            let (next, prob) = tables.transition(s, crate::game::ActionPair { robot: r, human: h });
            for (&sn, &p) in next.iter().zip(prob) {
                let node = (t + 1 < self.horizon && !tables.is_terminal(sn)).then(|| self.node(t + 1, sn, &post));
                out.push(Child { human_action: h, on_path, next_state: sn, probability: p, node });
            }
        }
        out
    }
}

#[cfg(test)]
#[allow(clippy::float_cmp)] // exact 0/1 values and point masses
mod tests {
    use super::*;
    use crate::game::{CirlGame, CompiledGame};

    /// Turn 1: the human signals 0 or 1 (free); turn 2: the robot guesses θ ∈ {0, 1}
    /// and is paid 1 if right.
    struct Signal {
        prior: Vec<f64>,
    }
    impl CirlGame for Signal {
        type State = u8;
        type HumanAction = u8;
        type RobotAction = u8;
        type Objective = u8;
        fn initial_state(&self) -> u8 {
            0
        }
        fn objectives(&self) -> Vec<u8> {
            vec![0, 1]
        }
        fn prior(&self) -> Vec<f64> {
            self.prior.clone()
        }
        fn human_actions(&self, s: &u8) -> Vec<u8> {
            if *s == 0 { vec![0, 1] } else { vec![0] }
        }
        fn robot_actions(&self, s: &u8) -> Vec<u8> {
            if *s == 0 { vec![0] } else { vec![0, 1] }
        }
        fn transition(&self, s: &u8, _: &u8, _: &u8) -> Vec<(u8, f64)> {
            vec![(s + 1, 1.0)]
        }
        fn reward(&self, s: &u8, _: &u8, r: &u8, th: &u8) -> f64 {
            f64::from(u8::from(*s == 1 && r == th))
        }
        fn is_terminal(&self, s: &u8) -> bool {
            *s == 2
        }
        fn discount(&self) -> f64 {
            1.0
        }
        fn horizon(&self) -> Option<usize> {
            Some(2)
        }
    }

    fn solve(prior: Vec<f64>, solver: ExactSolver) -> Solution {
        solver.solve(&CompiledGame::new(&Signal { prior }).unwrap()).unwrap()
    }

    #[test]
    fn the_robot_guesses_the_more_likely_objective_and_ties_go_first() {
        // The literal human knows the robot would know θ: signals are uninformative, so
        // the robot guesses by the prior.
        let lit = ExactSolver::literal(Rationality::rational());
        let sol = solve(vec![0.3, 0.7], lit);
        assert_eq!(sol.values().as_slice(), &[0.0, 1.0]);
        assert!((sol.expected_value() - 0.7).abs() < 1e-15);
        let sol = solve(vec![0.5, 0.5], lit);
        assert_eq!(sol.values().as_slice(), &[1.0, 0.0], "a tie goes to the first guess");
        let root = sol.node(sol.root().unwrap());
        assert_eq!(root.children.len(), 2);
        assert!(root.children.iter().all(|c| c.on_path && c.node.is_some()));
        assert_eq!(sol.stats().fixed_point_iterations, 0);
    }

    #[test]
    fn babbling_is_a_fixed_point_and_counted() {
        // Both starts are uniform here, so the default selection runs one start per node.
        let sol = solve(vec![0.5, 0.5], ExactSolver::pedagogic(Rationality::boltzmann(2.0).unwrap()));
        assert!((sol.expected_value() - 0.5).abs() < 1e-15);
        let root = sol.node(sol.root().unwrap());
        assert_eq!(root.start, Some(Start::Literal));
        assert_eq!(root.human_policy.as_slice(), &[0.5; 4]);
        let s = sol.stats();
        assert_eq!((s.nonconverged_runs, s.nonconverged_nodes), (0, 0));
        // One run per (node, robot action): one robot action at s0, two guesses at the leaf.
        assert_eq!((s.nodes, s.fixed_point_runs), (2, 3));
        assert!(s.fixed_point_iterations >= s.fixed_point_runs);
    }

    #[test]
    fn a_terminal_start_has_no_root() {
        struct Done;
        impl CirlGame for Done {
            type State = ();
            type HumanAction = ();
            type RobotAction = ();
            type Objective = u8;
            fn initial_state(&self) {}
            fn objectives(&self) -> Vec<u8> {
                vec![0]
            }
            fn prior(&self) -> Vec<f64> {
                vec![1.0]
            }
            fn human_actions(&self, _: &()) -> Vec<()> {
                vec![]
            }
            fn robot_actions(&self, _: &()) -> Vec<()> {
                vec![]
            }
            fn transition(&self, _: &(), _: &(), _: &()) -> Vec<((), f64)> {
                vec![]
            }
            fn reward(&self, _: &(), _: &(), _: &(), _: &u8) -> f64 {
                0.0
            }
            fn is_terminal(&self, _: &()) -> bool {
                true
            }
            fn discount(&self) -> f64 {
                1.0
            }
            fn horizon(&self) -> Option<usize> {
                Some(3)
            }
        }
        let sol = ExactSolver::pedagogic(Rationality::rational()).solve(&CompiledGame::new(&Done).unwrap()).unwrap();
        assert_eq!(sol.root(), None);
        assert_eq!(sol.expected_value(), 0.0);
        assert!(sol.reachable().is_empty());
    }
}
