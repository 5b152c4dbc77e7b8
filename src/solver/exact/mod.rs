//! The exact finite-horizon solver: backward induction over reachable beliefs.

mod solution;

pub use solution::{Child, Node, Stats, TreeSolution};

use std::sync::Arc;
use std::time::Instant;

use nalgebra::DVector;

use super::memo::{Key, Memo};
use super::{NodeBackup, NodeRun, Observer, Point, Solver, Termination};
use crate::belief;
use crate::error::{Error, Result};
use crate::game::{HumanActionId, NodeId, RobotActionId, StateId, Tables};
use crate::human::{HumanKind, HumanModel, LiteralHuman};
use crate::limits::{Meter, bytes};
use crate::pedagogic::Backup;

/// Exact finite-horizon solver: backward induction over the beliefs reachable from
/// `(s0, b0)`, memoised on `(t, s, b rounded to 1e-10)`. Its solution concept is the
/// subgame-perfect equilibrium ([`super::Concept::Equilibrium`]).
///
/// At every node it backs up each robot action with the human model (the pedagogic
/// fixed point of eq. 4 with the model's [`Selection`](crate::pedagogic::Selection), or the
/// literal policy), picks `a_R*` by eq. 3 with the first-action tie rule, and records the
/// belief, the human policy, Q and the value per θ. `V_t = 0` at the horizon and in
/// terminal states.
///
/// # Errors
/// [`Error::MissingHorizon`] if the game has no horizon; the literal human's errors
/// ([`LiteralHuman::new`]); a choice rule whose output is not a distribution;
/// [`Error::NotConverged`] under strict fixed-point options; [`Error::BudgetExceeded`]
/// when the belief tree passes the game's memory budget or its evaluations of `Q(π)` pass
/// the work budget ([`crate::limits`]); [`Error::NonFinite`] if a node's value overflows.
/// The solver does not recurse: any horizon runs on a small stack.
///
/// # Example
/// ```
/// use cirl::prelude::*;
/// let game = CompiledGame::new(&CountChefWorld::table1())?;
/// let beta = Boltzmann::new(5.0)?;
/// let cirl = ExactSolver::new(HumanModel::pedagogic(beta)).solve(&game)?;
/// assert!((cirl.expected_value() - 0.9727).abs() < 5e-5); // Table 1 of the paper
/// let irl = ExactSolver::new(HumanModel::literal(Rational)).solve(&game)?;
/// assert!((irl.expected_value() - 0.7083).abs() < 5e-5);
/// # Ok::<(), cirl::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct ExactSolver {
    human: HumanModel,
}

impl ExactSolver {
    /// The solver for this human.
    pub fn new(human: HumanModel) -> Self {
        Self { human }
    }

    /// The human model.
    pub fn human(&self) -> &HumanModel {
        &self.human
    }
}

/// Progress is reported every this many new nodes.
const PROGRESS_NODES: usize = 4096;

impl Solver for ExactSolver {
    type Output = TreeSolution;

    fn solve_observed(&self, tables: &Arc<Tables>, observer: &mut dyn Observer) -> Result<TreeSolution> {
        let horizon = tables.horizon().ok_or(Error::MissingHorizon { discount: tables.discount() })?;
        let literal = super::literal_for(tables, &self.human)?;
        let backup = Backup::new(&self.human, tables.discount())?;
        let limits = tables.limits();
        let mut ctx = Ctx {
            tables,
            literal: literal.as_ref(),
            backup: &backup,
            kind: self.human.kind(),
            horizon,
            nodes: Vec::new(),
            memo: Memo::default(),
            stats: Stats::default(),
            memory: limits.memory_meter("bytes of the belief tree (exact solver nodes)"),
            node_bytes: (0..tables.num_states()).map(|s| node_bytes(tables, s)).collect(),
            work: limits.work_meter("evaluations of Q(π) (exact solver)"),
            observer,
            start: Instant::now(),
        };
        let s0 = tables.initial_state();
        let root = if tables.terminal_at(s0.index()) {
            None
        } else {
            Some(ctx.solve_from(s0.index(), tables.prior().as_slice())?)
        };
        let nt = tables.num_objectives();
        let values = root.map_or_else(|| DVector::zeros(nt), |r| ctx.nodes[r.index()].value.clone());
        ctx.stats.nodes = ctx.nodes.len();
        ctx.stats.nonconverged_nodes = ctx.nodes.iter().filter(|n| n.nonconverged > 0).count();
        let done = ctx.nodes.len() as u64;
        ctx.observer.progress(&super::progress("exact", "nodes", done, Some(done), ctx.start));
        let stats = ctx.stats;
        let termination = Termination::backward(horizon, stats.fixed_point_runs, stats.nonconverged_runs);
        Ok(TreeSolution {
            tables: Arc::clone(tables),
            nodes: ctx.nodes,
            memo: ctx.memo,
            root,
            values,
            horizon,
            stats,
            termination,
        })
    }
}

struct Ctx<'a> {
    tables: &'a Tables,
    literal: Option<&'a LiteralHuman>,
    backup: &'a Backup,
    kind: HumanKind,
    horizon: usize,
    nodes: Vec<Node>,
    memo: Memo,
    stats: Stats,
    memory: Meter,
    /// [`node_bytes`] per state, computed once.
    node_bytes: Vec<u64>,
    work: Meter,
    observer: &'a mut dyn Observer,
    start: Instant,
}

/// A node `(t, s, b)` whose backup is in progress: it waits for the node `pending` of the
/// next turn, which is on the stack above it.
struct Frame {
    key: Key,
    t: usize,
    s: usize,
    b: Vec<f64>,
    run: NodeRun,
    /// The backup, once every robot action is backed up; the children are read next.
    backup: Option<NodeBackup>,
}

/// A node of the next turn that a frame needs and the memo does not have.
struct Missing {
    t: usize,
    s: usize,
    b: Vec<f64>,
}

impl Ctx<'_> {
    /// Solves the tree below `(0, s, b)` depth first with an explicit stack (no recursion:
    /// any horizon fits), in the order a recursion would solve it, so node ids and values
    /// do not depend on the traversal. `s` is not terminal.
    fn solve_from(&mut self, s: usize, b: &[f64]) -> Result<NodeId> {
        let mut stack = vec![self.frame(0, s, b.to_vec())?];
        loop {
            let Some(frame) = stack.last_mut() else {
                return Err(crate::pedagogic::stalled());
            };
            let missing = match self.advance(frame)? {
                Ok(node) => {
                    let key = frame.key.clone();
                    stack.pop();
                    let id = self.store(key, node)?;
                    if stack.is_empty() {
                        return Ok(id);
                    }
                    continue;
                }
                Err(missing) => missing,
            };
            let child = self.frame(missing.t, missing.s, missing.b)?;
            stack.push(child);
        }
    }

    /// A new frame for `(t, s, b)`, counted against the memory budget.
    fn frame(&mut self, t: usize, s: usize, b: Vec<f64>) -> Result<Frame> {
        let key = Key::new(t, s, &b);
        self.memory.add(self.node_bytes[s])?;
        Ok(Frame { key, t, s, b, run: NodeRun::new(self.tables.nr(s)), backup: None })
    }

    /// Runs a frame on: its finished node, or the next-turn node it is waiting for.
    fn advance(&mut self, frame: &mut Frame) -> Result<std::result::Result<Node, Missing>> {
        let (tables, horizon, t, s) = (self.tables, self.horizon, frame.t, frame.s);
        let mut missing = None;
        if frame.backup.is_none() {
            let point =
                Point { tables, backup: self.backup, kind: self.kind, literal: self.literal, t, s, b: &frame.b };
            let (nodes, memo) = (&self.nodes, &self.memo);
            // out[θ] = Σ_s' T(s' | s, h, r)·V_{t+1}(s', b')[θ], or pending on the first
            // successor that is not solved yet.
            let mut continuation = |r: usize, h: usize, post: &[f64], out: &mut [f64]| -> Result<bool> {
                out.fill(0.0);
                if t + 1 >= horizon {
                    return Ok(true);
                }
                let (next, prob) = tables.trans(s, r, h);
                for (&sn, &p) in next.iter().zip(prob) {
                    if tables.terminal_at(sn.index()) {
                        continue;
                    }
                    let Some(&id) = memo.get(&Key::new(t + 1, sn.index(), post)) else {
                        missing = Some(Missing { t: t + 1, s: sn.index(), b: post.to_vec() });
                        return Ok(false);
                    };
                    for (o, v) in out.iter_mut().zip(nodes[id.index()].value.iter()) {
                        *o += p * v;
                    }
                }
                Ok(true)
            };
            match frame.run.resume(&point, &mut continuation)? {
                Some(nb) => frame.backup = Some(nb),
                None => return missing.map(Err).ok_or_else(crate::pedagogic::stalled),
            }
        }
        let Some(nb) = frame.backup.as_ref() else { return Err(crate::pedagogic::stalled()) };
        let children = match self.children(t, s, nb.robot_action, &frame.b, nb.fixed_point.policy.as_slice())? {
            Ok(children) => children,
            Err(missing) => return Ok(Err(missing)),
        };
        let Some(nb) = frame.backup.take() else { return Err(crate::pedagogic::stalled()) };
        let (runs, iterations, nonconverged) = nb.counts;
        self.stats.fixed_point_runs += runs;
        self.stats.fixed_point_iterations += iterations;
        self.stats.nonconverged_runs += nonconverged;
        // Q evaluations: the fixed-point iterations, or one per robot action (literal).
        self.work.add(iterations.max(nb.robot_values.len()) as u64)?;
        let fp = nb.fixed_point;
        crate::error::check_finite(
            "a node value of the exact solver",
            fp.value.iter().chain(nb.robot_values.iter()).copied(),
            || format!("turn {t}, state {s}"),
        )?;
        Ok(Ok(Node {
            turn: t,
            state: StateId::new(s),
            belief: DVector::from_vec(std::mem::take(&mut frame.b)),
            robot_action: RobotActionId::new(nb.robot_action),
            robot_values: nb.robot_values,
            human_policy: fp.policy,
            q: fp.q,
            value: fp.value,
            start: (self.kind == HumanKind::Pedagogic).then_some(fp.start),
            nonconverged,
            children,
        }))
    }

    /// Stores a finished node under its key.
    fn store(&mut self, key: Key, node: Node) -> Result<NodeId> {
        self.nodes.push(node);
        let id = NodeId::new(self.nodes.len() - 1);
        self.memo.insert(key, id);
        if self.nodes.len().is_multiple_of(PROGRESS_NODES) {
            let p = super::progress("exact", "nodes", self.nodes.len() as u64, None, self.start);
            self.observer.progress(&p);
        }
        Ok(id)
    }

    /// The successors under `(r, π)`: the same belief transitions and memo keys as the
    /// last evaluation of `Q(π)`, so every node is already solved (a missing one is
    /// solved first all the same).
    fn children(
        &self,
        t: usize,
        s: usize,
        r: usize,
        b: &[f64],
        policy: &[f64],
    ) -> Result<std::result::Result<Vec<Child>, Missing>> {
        let tables = self.tables;
        let pi = crate::human::table(policy, tables.nh(s));
        let mut post = vec![0.0; tables.num_objectives()];
        let mut out = Vec::new();
        for h in 0..tables.nh(s) {
            let on_path = belief::transition_into(b, |k| pi[(h, k)], &mut post);
            let (next, prob) = tables.trans(s, r, h);
            for (&sn, &p) in next.iter().zip(prob) {
                let node = if t + 1 < self.horizon && !tables.terminal_at(sn.index()) {
                    match self.memo.get(&Key::new(t + 1, sn.index(), &post)) {
                        Some(&id) => Some(id),
                        None => return Ok(Err(Missing { t: t + 1, s: sn.index(), b: post })),
                    }
                } else {
                    None
                };
                out.push(Child { human_action: HumanActionId::new(h), on_path, next_state: sn, probability: p, node });
            }
        }
        Ok(Ok(out))
    }
}

/// The estimated bytes of one node at state `s`: its belief, policy, Q and values, its
/// children, its memo entry, and the frame while it is solved.
fn node_bytes(tables: &Tables, s: usize) -> u64 {
    let (nh, nr, nt) = (tables.nh(s) as f64, tables.nr(s) as f64, tables.num_objectives() as f64);
    let children: f64 = (0..tables.nr(s))
        .map(|r| (0..tables.nh(s)).map(|h| tables.trans(s, r, h).0.len()).sum::<usize>() as f64)
        .fold(0.0, f64::max);
    let floats = nt * 3.0 + 2.0 * nh * nt + nr + 6.0 * nh * nt;
    let total = bytes::<Node>(1.0) + bytes::<f64>(floats) + bytes::<Child>(children) + bytes::<i64>(nt) + 96.0;
    total as u64
}

#[cfg(test)]
#[allow(clippy::float_cmp)] // exact 0/1 values and point masses
mod tests {
    use super::*;
    use crate::game::{CirlGame, CompiledGame};
    use crate::human::{Boltzmann, Rational};
    use crate::pedagogic::Start;
    use crate::robot::Policy;
    use crate::solver::Solution;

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

    fn solve(prior: Vec<f64>, human: HumanModel) -> TreeSolution {
        ExactSolver::new(human).solve(&CompiledGame::new(&Signal { prior }).unwrap()).unwrap()
    }

    #[test]
    fn the_robot_guesses_the_more_likely_objective_and_ties_go_first() {
        // The literal human knows the robot would know θ: signals are uninformative, so
        // the robot guesses by the prior.
        let lit = HumanModel::literal(Rational);
        let sol = solve(vec![0.3, 0.7], lit.clone());
        assert_eq!(sol.values().as_slice(), &[0.0, 1.0]);
        assert!((sol.expected_value() - 0.7).abs() < 1e-15);
        let sol = solve(vec![0.5, 0.5], lit);
        assert_eq!(sol.values().as_slice(), &[1.0, 0.0], "a tie goes to the first guess");
        let root = sol.node(sol.root().unwrap()).unwrap();
        assert_eq!(root.children.len(), 2);
        assert!(root.children.iter().all(|c| c.on_path && c.node.is_some()));
        assert_eq!(sol.stats().fixed_point_iterations, 0);
        assert!(sol.termination().is_converged());
    }

    #[test]
    fn babbling_is_a_fixed_point_and_counted() {
        // Both starts are uniform here, so the default selection runs one start per node.
        let sol = solve(vec![0.5, 0.5], HumanModel::pedagogic(Boltzmann::new(2.0).unwrap()));
        assert!((sol.expected_value() - 0.5).abs() < 1e-15);
        let root = sol.node(sol.root().unwrap()).unwrap();
        assert_eq!(root.start, Some(Start::Literal));
        assert_eq!(root.human_policy.as_slice(), &[0.5; 4]);
        let s = sol.stats();
        assert_eq!((s.nonconverged_runs, s.nonconverged_nodes), (0, 0));
        // One run per (node, robot action): one robot action at s0, two guesses at the leaf.
        assert_eq!((s.nodes, s.fixed_point_runs), (2, 3));
        assert!(s.fixed_point_iterations >= s.fixed_point_runs);
        assert_eq!(sol.termination().fixed_point_runs, 3);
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
        let sol = ExactSolver::new(HumanModel::pedagogic(Rational)).solve(&CompiledGame::new(&Done).unwrap()).unwrap();
        assert_eq!(sol.root(), None);
        assert_eq!(sol.expected_value(), 0.0);
        assert!(sol.reachable().is_empty());
        let t = sol.tables().clone();
        assert!(matches!(sol.decide(0, t.initial_state(), t.prior()), Err(Error::OutsideStateSpace { .. })));
    }
}
