//! Hostile input: one test per class of the hardening issue. Each reproduction gives a
//! typed error or a correct result, within bounded time and memory; none panics, aborts or
//! returns a non-finite number as `Ok`.
//!
//! The deep-recursion tests run on threads with small stacks (128–512 KiB): a solver that
//! recursed once per turn would overflow them at these horizons.

mod common;

use std::cell::Cell;
use std::sync::Arc;

use cirl::belief::{Belief, SimplexGrid};
use cirl::domains::{ChefWorld, CountAction, CountChefWorld};
use cirl::eval::{closed_loop, evaluate, humans, most_likely_episode, rollout, seeded};
use cirl::game::{
    ActionPair, CirlGame, CompileOptions, CompiledGame, HumanActionId, Model, RobotActionId, StateId, Views,
};
use cirl::human::{Boltzmann, HumanModel, LiteralHuman, Rational};
use cirl::limits::Limits;
use cirl::pedagogic::Selection;
use cirl::pomdp::{Names, Pomdp};
use cirl::prelude::{Solution, Solver};
use cirl::robot::{BeliefRobot, Robot};
use cirl::solver::Run;
use cirl::solver::{Budget, ExactSolver, GridSolver, PlanSolver, PointBasedSolver, Pomcp, Rollout};
use cirl::{Error, Result};
use common::Toy;

/// A chain of `length` states `0 → 1 → …` whose last state loops on itself (or is
/// terminal), with `nh × nr` actions that all lead on, `nt` objectives and the reward
/// `reward(state)` for every action and objective.
#[derive(Debug, Clone)]
struct Chain {
    length: u32,
    nh: usize,
    nr: usize,
    nt: usize,
    horizon: Option<usize>,
    discount: f64,
    last_terminal: bool,
    reward: fn(u32) -> f64,
}

impl Chain {
    /// One state, looping: every turn pays 1.
    fn one_state(horizon: Option<usize>) -> Self {
        Self { length: 1, nh: 1, nr: 1, nt: 2, horizon, discount: 1.0, last_terminal: false, reward: |_| 1.0 }
    }
}

impl CirlGame for Chain {
    type State = u32;
    type HumanAction = usize;
    type RobotAction = usize;
    type Objective = usize;
    type Reward = f64;
    fn initial_state(&self) -> u32 {
        0
    }
    fn objectives(&self) -> Vec<usize> {
        (0..self.nt).collect()
    }
    fn prior(&self) -> Vec<f64> {
        vec![1.0 / self.nt as f64; self.nt]
    }
    fn human_actions(&self, _: &u32) -> Vec<usize> {
        (0..self.nh).collect()
    }
    fn robot_actions(&self, _: &u32) -> Vec<usize> {
        (0..self.nr).collect()
    }
    fn transition(&self, s: &u32, _: &usize, _: &usize) -> Vec<(u32, f64)> {
        vec![((s + 1).min(self.length - 1), 1.0)]
    }
    fn reward(&self, s: &u32, _: &usize, _: &usize, _: &usize) -> f64 {
        (self.reward)(*s)
    }
    fn is_terminal(&self, s: &u32) -> bool {
        self.last_terminal && *s == self.length - 1
    }
    fn discount(&self) -> f64 {
        self.discount
    }
    fn horizon(&self) -> Option<usize> {
        self.horizon
    }
}

/// Runs `f` on a thread with a `kib` KiB stack and returns its result.
fn small_stack<T: Send + 'static>(kib: usize, f: impl FnOnce() -> T + Send + 'static) -> T {
    std::thread::Builder::new().stack_size(kib << 10).spawn(f).unwrap().join().unwrap()
}

fn budget_of(e: &Error) -> Option<&'static str> {
    match e {
        Error::BudgetExceeded { setting, .. } => Some(setting),
        _ => None,
    }
}

fn pedagogic(beta: f64) -> HumanModel {
    HumanModel::pedagogic(Boltzmann::new(beta).unwrap())
}

// 1. No recursion deeper than a constant.

#[test]
fn class1_the_exact_solver_and_the_evaluator_reach_horizon_100_000_on_a_small_stack() {
    let (value, nodes, evaluated) = small_stack(256, || {
        let game = CompiledGame::new(&Chain::one_state(Some(100_000))).unwrap();
        let solver = ExactSolver::new(pedagogic(1.0)).with_selection(Selection::UniformStart).unwrap();
        let sol = solver.solve(&game, Run::default()).unwrap();
        let ev = evaluate(&game, &sol).unwrap();
        (sol.expected_value(), sol.stats().nodes, ev.expected)
    });
    // One node per turn (the belief never moves), one reward of 1 per turn.
    assert_eq!((value, nodes, evaluated), (100_000.0, 100_000, 100_000.0));
}

#[test]
fn class1_a_chain_costs_the_same_work_every_turn_under_every_human() {
    // The work of a chain's exact solve, counted rather than timed: one memo entry and one
    // node per turn, and fixed-point runs and evaluations of Q(π) that grow linearly with
    // the turns, for the literal human and the pedagogic one under every selection
    // (`examples/growth.rs` times it to 10^6 turns).
    let pedagogic = || ExactSolver::new(pedagogic(5.0));
    let solvers = [
        ExactSolver::new(HumanModel::literal(Boltzmann::new(5.0).unwrap())),
        pedagogic(),
        pedagogic().with_selection(Selection::LiteralStart).unwrap(),
        pedagogic().with_selection(Selection::UniformStart).unwrap(),
        pedagogic().with_selection(Selection::Enumerated).unwrap(),
    ];
    for (nh, nt) in [(1, 2), (2, 1)] {
        for solver in &solvers {
            let work = |n: usize| {
                let game = CompiledGame::new(&Chain { nh, nt, ..Chain::one_state(Some(n)) }).unwrap();
                let st = solver.solve(&game, Run::default()).unwrap().stats().clone();
                assert_eq!((st.nodes, st.memo_nodes()), (n, n - 1), "{nh} × {nt}, {n} turns: {solver:?}");
                (st.fixed_point_runs, st.fixed_point_iterations)
            };
            // w(n) = a + b·n: the step from 10^3 to 10^4 turns is nine steps of 10^3.
            let (w1, w2, w10) = (work(1_000), work(2_000), work(10_000));
            assert_eq!(w10.0 - w1.0, 9 * (w2.0 - w1.0), "runs, {nh} × {nt}: {solver:?}");
            assert_eq!(w10.1 - w1.1, 9 * (w2.1 - w1.1), "iterations, {nh} × {nt}: {solver:?}");
        }
    }
}

#[test]
fn class1_pomcp_simulations_as_deep_as_its_depth_limit_fit_a_small_stack() {
    let value = small_stack(128, || {
        // No horizon and γ close to 1: the search's own depth limit (10 000) applies.
        let chain = Chain { discount: 0.9999999, ..Chain::one_state(None) };
        let game = CompiledGame::new(&chain).unwrap();
        let p = Pomcp::new(pedagogic(2.0))
            .with_rollout(Rollout::Uniform)
            .with_literal_prior(0.0)
            .unwrap()
            .with_budget(Budget::Simulations(3000))
            .unwrap();
        p.search(&game, 0, game.tables().initial_state(), game.tables().prior(), Run::default()).unwrap().value
    });
    // Every simulation earns 1 for 10 000 turns: Σ γ^t = (1 − γ^10000)/(1 − γ).
    let g: f64 = 0.9999999;
    let exact = (1.0 - g.powi(10_000)) / (1.0 - g);
    assert!((value - exact).abs() < 1e-6 * exact, "{value} vs {exact}");
}

#[test]
fn class1_the_pomdp_expectimax_reaches_horizon_100_000_on_a_small_stack() {
    let text =
        "discount: 1.0\nstates: 1\nactions: 1\nobservations: 1\nT: * identity\nO: * uniform\nR: * : * : * : * 1.0\n";
    let v = small_stack(256, move || {
        Pomdp::parse(text, &cirl::limits::Limits::default())
            .unwrap()
            .value(100_000, &cirl::limits::Limits::default())
            .unwrap()
    });
    assert_eq!(v, 100_000.0);
}

// 2. Size arithmetic: horizons that would overflow or ask for terabytes.

#[test]
fn class2_huge_horizons_are_budget_errors_before_anything_is_allocated() {
    for h in [usize::MAX, 1 << 40] {
        let game = CompiledGame::new(&Chain::one_state(Some(h))).unwrap();
        let t = game.tables();
        let e = LiteralHuman::new(t, &Rational).unwrap_err();
        assert_eq!(budget_of(&e), Some("Limits::with_memory"), "{e}");
        for e in [
            ExactSolver::new(HumanModel::literal(Rational)).solve(&game, Run::default()).unwrap_err(),
            ExactSolver::new(HumanModel::pedagogic(Rational)).solve(&game, Run::default()).unwrap_err(),
            PlanSolver::new(HumanModel::pedagogic(Rational)).solve(&game, Run::default()).unwrap_err(),
            PointBasedSolver::new(HumanModel::pedagogic(Rational)).solve(&game, Run::default()).unwrap_err(),
            GridSolver::new(HumanModel::pedagogic(Rational)).solve(&game, Run::default()).unwrap_err(),
        ] {
            assert!(budget_of(&e).is_some(), "horizon {h}: {e}");
        }
    }
    // ChefWorld at horizon 10^6: the literal tables would take about 14 GB.
    let game = CompiledGame::new(&ChefWorld::paper()).unwrap().with_horizon(Some(1_000_000)).unwrap();
    let e = LiteralHuman::new(game.tables(), &Rational).unwrap_err();
    assert!(matches!(e, Error::BudgetExceeded { needed, .. } if needed > 1e10), "{e}");
}

// 3. Non-finite results are errors.

#[test]
fn class3_overflowing_values_are_non_finite_errors_in_every_solver() {
    let game = CompiledGame::new(&Toy { reward_override: Some(1e308), ..Toy::default() }).unwrap();
    let non_finite = |e: Error| assert!(matches!(e, Error::NonFinite { .. }), "{e}");
    non_finite(LiteralHuman::new(game.tables(), &Rational).unwrap_err());
    for human in [HumanModel::literal(Rational), HumanModel::pedagogic(Rational), pedagogic(2.0)] {
        non_finite(ExactSolver::new(human.clone()).solve(&game, Run::default()).unwrap_err());
        non_finite(
            GridSolver::new(human.clone()).with_resolution(2).unwrap().solve(&game, Run::default()).unwrap_err(),
        );
        non_finite(PlanSolver::new(human.clone()).solve(&game, Run::default()).unwrap_err());
        non_finite(PointBasedSolver::new(human.clone()).solve(&game, Run::default()).unwrap_err());
        let p = Pomcp::new(human).with_rollout(Rollout::Uniform).with_budget(Budget::Simulations(200)).unwrap();
        non_finite(
            p.search(&game, 0, game.tables().initial_state(), game.tables().prior(), Run::default()).unwrap_err(),
        );
    }
    // The literal POMDP is never written with a NaN in it.
    non_finite(Pomdp::literal(game.tables(), &Rational, &Names::indices(game.tables())).unwrap_err());
    let text =
        "discount: 1.0\nstates: 1\nactions: 1\nobservations: 1\nT: * identity\nO: * uniform\nR: * : * : * : * 1e308\n";
    non_finite(
        Pomdp::parse(text, &cirl::limits::Limits::default())
            .unwrap()
            .value(3, &cirl::limits::Limits::default())
            .unwrap_err(),
    );
}

#[test]
fn class3_a_forward_sum_that_overflows_is_an_error_where_the_backward_one_is_finite() {
    // Rewards 1e308, 1e308, −1e308: backward induction gives 1e308 + (1e308 − 1e308),
    // the forward sum (1e308 + 1e308) − 1e308 = ∞.
    let chain = Chain {
        length: 4,
        last_terminal: true,
        horizon: Some(3),
        reward: |s| [1e308, 1e308, -1e308, 0.0][s as usize],
        ..Chain::one_state(None)
    };
    let game = CompiledGame::new(&chain).unwrap();
    // The literal human's table overflows where the chain cannot be (state 0 at turn 1:
    // 1e308 + 1e308), so the literal model is an error; the uniform start needs no table.
    let e = ExactSolver::new(HumanModel::literal(Rational)).solve(&game, Run::default()).unwrap_err();
    assert!(matches!(e, Error::NonFinite { what: "a literal human's Q value", .. }), "{e}");
    let solver = ExactSolver::new(HumanModel::pedagogic(Rational)).with_selection(Selection::UniformStart).unwrap();
    let sol = solver.solve(&game, Run::default()).unwrap();
    assert_eq!(sol.expected_value(), 1e308);
    let e = evaluate(&game, &sol).unwrap_err();
    assert!(matches!(e, Error::NonFinite { .. }), "{e}");
    let e = rollout(&game, &sol, &0, &mut seeded(1)).unwrap_err();
    assert!(matches!(e, Error::NonFinite { .. }), "{e}");
    assert!(matches!(most_likely_episode(&game, &sol, &0), Err(Error::NonFinite { .. })));
}

#[test]
fn class3_a_budget_that_allows_no_simulation_is_an_error() {
    let game = CompiledGame::new(&CountChefWorld::table1()).unwrap();
    let p = Pomcp::new(pedagogic(5.0)).with_budget(Budget::Time(std::time::Duration::from_nanos(1))).unwrap();
    let e = p.search(&game, 0, game.tables().initial_state(), game.tables().prior(), Run::default()).unwrap_err();
    assert!(matches!(e, Error::BudgetExceeded { limit: 0, .. }), "{e}");
}

// 4. Grid sizes.

#[test]
fn class4_grids_that_would_wrap_truncate_or_not_fit_are_errors() {
    assert!(matches!(SimplexGrid::new(2, usize::MAX), Err(Error::InvalidParameter { name: "resolution", .. })));
    assert!(matches!(SimplexGrid::new(1000, 2), Err(Error::BudgetExceeded { .. })));
    // One objective at resolution 2^32 used to truncate to the point [0.0].
    let one = CompiledGame::new(&Chain { nt: 1, ..Chain::one_state(Some(3)) }).unwrap();
    let e = GridSolver::new(pedagogic(1.0)).with_resolution(1 << 32).unwrap().solve(&one, Run::default()).unwrap_err();
    assert!(matches!(e, Error::InvalidParameter { name: "resolution", .. }), "{e}");
    let ok = GridSolver::new(pedagogic(1.0))
        .with_resolution(u32::MAX as usize)
        .unwrap()
        .solve(&one, Run::default())
        .unwrap();
    assert_eq!(ok.expected_value(), 3.0);
    // The point-based solver's default grid over 1000 objectives.
    let wide = CompiledGame::new(&Chain { nt: 1000, ..Chain::one_state(Some(2)) }).unwrap();
    let e = PointBasedSolver::new(HumanModel::pedagogic(Rational)).solve(&wide, Run::default()).unwrap_err();
    assert!(budget_of(&e).is_some(), "{e}");
}

// 5. The compiler.

/// A game whose answers change between calls (unless it is honest), counting them.
#[derive(Default)]
struct Fickle {
    honest: bool,
    horizon_calls: Cell<usize>,
    discount_calls: Cell<usize>,
    prior_calls: Cell<usize>,
}

impl CirlGame for Fickle {
    type State = u8;
    type HumanAction = u8;
    type RobotAction = u8;
    type Objective = u8;
    type Reward = f64;
    fn initial_state(&self) -> u8 {
        0
    }
    fn objectives(&self) -> Vec<u8> {
        vec![0, 1]
    }
    fn prior(&self) -> Vec<f64> {
        self.prior_calls.set(self.prior_calls.get() + 1);
        if self.honest || self.prior_calls.get() == 1 { vec![0.5, 0.5] } else { vec![2.0, -1.0] }
    }
    fn human_actions(&self, _: &u8) -> Vec<u8> {
        vec![0, 1]
    }
    fn robot_actions(&self, _: &u8) -> Vec<u8> {
        vec![0, 1]
    }
    fn transition(&self, s: &u8, _: &u8, _: &u8) -> Vec<(u8, f64)> {
        vec![(s + 1, 1.0)]
    }
    fn reward(&self, _: &u8, h: &u8, r: &u8, th: &u8) -> f64 {
        f64::from(u8::from(h == th && r == th))
    }
    fn is_terminal(&self, s: &u8) -> bool {
        *s >= 2
    }
    fn discount(&self) -> f64 {
        self.discount_calls.set(self.discount_calls.get() + 1);
        if self.honest || self.discount_calls.get() == 1 { 1.0 } else { f64::NAN }
    }
    fn horizon(&self) -> Option<usize> {
        self.horizon_calls.set(self.horizon_calls.get() + 1);
        if self.honest || self.horizon_calls.get() == 1 { Some(2) } else { Some(0) }
    }
}

#[test]
fn class5_each_game_method_is_called_once_and_what_is_stored_is_what_was_checked() {
    let fickle = Fickle::default();
    let game = CompiledGame::new(&fickle).unwrap();
    assert_eq!((fickle.horizon_calls.get(), fickle.discount_calls.get(), fickle.prior_calls.get()), (1, 1, 1));
    let t = game.tables();
    assert_eq!((t.horizon(), t.discount(), t.prior().as_slice()), (Some(2), 1.0, &[0.5, 0.5][..]));
    let sol = ExactSolver::new(HumanModel::pedagogic(Rational)).solve(&game, Run::default()).unwrap();
    let honest = CompiledGame::new(&Fickle { honest: true, ..Fickle::default() }).unwrap();
    let twin = ExactSolver::new(HumanModel::pedagogic(Rational)).solve(&honest, Run::default()).unwrap();
    assert_eq!(sol.expected_value(), twin.expected_value());
    // The game read on demand reads its settings once too.
    let fickle = Fickle::default();
    let lazy = cirl::game::GenerativeGame::new(&fickle).unwrap();
    assert_eq!((fickle.horizon_calls.get(), fickle.discount_calls.get(), fickle.prior_calls.get()), (1, 1, 1));
    assert_eq!((lazy.horizon(), lazy.discount(), lazy.prior().as_slice()), (Some(2), 1.0, &[0.5, 0.5][..]));
    // Turn 0: the human signals θ and is paid if the robot's guess matches (1/2); turn 1:
    // the robot has read the signal and both are paid.
    assert!((sol.expected_value() - 1.5).abs() < 1e-12, "{}", sol.expected_value());
}

#[test]
fn class5_the_tables_are_sized_before_they_are_filled() {
    // One state with 10^4 × 10^4 actions and 10 objectives: 8 GB of rewards, refused
    // before the first reward is asked for.
    let wide = Chain { nh: 10_000, nr: 10_000, nt: 10, ..Chain::one_state(Some(1)) };
    let e = CompiledGame::new(&wide).unwrap_err();
    assert!(
        matches!(e, Error::BudgetExceeded { what: "bytes of the compiled tables", needed, .. } if needed > 8e9),
        "{e}"
    );
    // A chain of 40×40 actions and 20 objectives: each state adds 256 KB; the budget
    // stops it (here 64 MiB, so that the test is quick; 4 GiB by default).
    let chain = Chain { length: 20_000, nh: 40, nr: 40, nt: 20, ..Chain::one_state(Some(2)) };
    let small = CompileOptions::default().with_limits(Limits::default().with_memory(64 << 20).unwrap());
    let e = CompiledGame::with_options(&chain, small).unwrap_err();
    assert_eq!(budget_of(&e), Some("Limits::with_memory"), "{e}");
    // A count ChefWorld with one 20 001-ingredient recipe (a 40 KB argument).
    let long = vec![1u8; 20_001];
    match CountChefWorld::new(20_001, 1, vec![long], 2) {
        Err(e) => assert!(!matches!(e, Error::NonFinite { .. }), "{e}"),
        Ok(w) => {
            let e = CompiledGame::new(&w).unwrap_err();
            assert!(budget_of(&e).is_some(), "{e}");
        }
    }
}

/// One state whose every transition lists 10^5 successors, 7 distinct ones repeated.
struct Repeats;
impl CirlGame for Repeats {
    type State = u32;
    type HumanAction = ();
    type RobotAction = ();
    type Objective = u8;
    type Reward = f64;
    fn initial_state(&self) -> u32 {
        0
    }
    fn objectives(&self) -> Vec<u8> {
        vec![0]
    }
    fn prior(&self) -> Vec<f64> {
        vec![1.0]
    }
    fn human_actions(&self, _: &u32) -> Vec<()> {
        vec![()]
    }
    fn robot_actions(&self, _: &u32) -> Vec<()> {
        vec![()]
    }
    fn transition(&self, _: &u32, _: &(), _: &()) -> Vec<(u32, f64)> {
        (0..100_000u32).map(|i| ((i * 3) % 7, 1e-5)).collect()
    }
    fn reward(&self, s: &u32, _: &(), _: &(), _: &u8) -> f64 {
        f64::from(*s)
    }
    fn discount(&self) -> f64 {
        1.0
    }
    fn horizon(&self) -> Option<usize> {
        Some(2)
    }
}

#[test]
fn class5_repeated_successors_are_merged_in_order_of_appearance() {
    let game = CompiledGame::new(&Repeats).unwrap();
    let t = game.tables();
    let a = ActionPair::new(RobotActionId::new(0), HumanActionId::new(0));
    let (next, p) = t.transition(StateId::new(0), a).unwrap();
    let labels: Vec<u32> = next.iter().map(|&s| *game.state(s).unwrap()).collect();
    assert_eq!(labels, vec![0, 3, 6, 2, 5, 1, 4]);
    for (i, &pi) in p.iter().enumerate() {
        // 100 000 = 7·14 285 + 5: the first five successors appear once more.
        let count = if i < 5 { 14_286.0 } else { 14_285.0 };
        assert!((pi - count * 1e-5).abs() < 1e-9, "{i}: {pi}");
    }
}

// 6. A node budget in the exact pedagogic solver.

#[test]
fn class6_an_exploding_belief_tree_stops_at_the_budget() {
    // One state, 2×2 actions, 2 objectives, β = 2: the belief tree grows by about
    // ×3.7 a turn (2.08 M nodes at horizon 11, out of memory at 12 before the budget).
    let chain = Chain { nh: 2, nr: 2, nt: 2, horizon: Some(12), reward: |_| 0.0, ..Chain::one_state(None) };
    #[derive(Debug, Clone)]
    struct Informative(Chain);
    impl CirlGame for Informative {
        type State = u32;
        type HumanAction = usize;
        type RobotAction = usize;
        type Objective = usize;
        type Reward = f64;
        fn initial_state(&self) -> u32 {
            0
        }
        fn objectives(&self) -> Vec<usize> {
            self.0.objectives()
        }
        fn prior(&self) -> Vec<f64> {
            self.0.prior()
        }
        fn human_actions(&self, s: &u32) -> Vec<usize> {
            self.0.human_actions(s)
        }
        fn robot_actions(&self, s: &u32) -> Vec<usize> {
            self.0.robot_actions(s)
        }
        fn transition(&self, s: &u32, h: &usize, r: &usize) -> Vec<(u32, f64)> {
            self.0.transition(s, h, r)
        }
        fn reward(&self, _: &u32, h: &usize, r: &usize, th: &usize) -> f64 {
            f64::from(u8::from(h == th)) + 0.5 * f64::from(u8::from(r == th))
        }
        fn discount(&self) -> f64 {
            1.0
        }
        fn horizon(&self) -> Option<usize> {
            self.0.horizon
        }
    }
    let game = Informative(chain);
    for (limits, setting) in [
        (Limits::default().with_memory(32 << 20).unwrap(), "Limits::with_memory"),
        (Limits::default().with_work(100_000).unwrap(), "Limits::with_work"),
    ] {
        let g = CompiledGame::with_options(&game, CompileOptions::default().with_limits(limits)).unwrap();
        let e = ExactSolver::new(pedagogic(2.0)).solve(&g, Run::default()).unwrap_err();
        assert_eq!(budget_of(&e), Some(setting), "{e}");
        assert!(e.to_string().contains(setting));
    }
    // Within the budget the same game solves at a short horizon, and its value checks.
    let short = Informative(Chain { horizon: Some(3), ..game.0.clone() });
    let g = CompiledGame::new(&short).unwrap();
    let sol = ExactSolver::new(pedagogic(2.0)).solve(&g, Run::default()).unwrap();
    assert!((evaluate(&g, &sol).unwrap().expected - sol.expected_value()).abs() < 1e-9);
}

/// One state that loops, `nh × nr` actions, `nt` objectives and rewards scrambled over
/// `(a_H, a_R, θ)`, so that no stage, row or fixed point repeats another.
#[derive(Debug, Clone)]
struct Scrambled {
    nh: usize,
    nr: usize,
    nt: usize,
    horizon: usize,
}

impl CirlGame for Scrambled {
    type State = u32;
    type HumanAction = usize;
    type RobotAction = usize;
    type Objective = usize;
    type Reward = f64;
    fn initial_state(&self) -> u32 {
        0
    }
    fn objectives(&self) -> Vec<usize> {
        (0..self.nt).collect()
    }
    fn prior(&self) -> Vec<f64> {
        vec![1.0 / self.nt as f64; self.nt]
    }
    fn human_actions(&self, _: &u32) -> Vec<usize> {
        (0..self.nh).collect()
    }
    fn robot_actions(&self, _: &u32) -> Vec<usize> {
        (0..self.nr).collect()
    }
    fn transition(&self, _: &u32, _: &usize, _: &usize) -> Vec<(u32, f64)> {
        vec![(0, 1.0)]
    }
    fn reward(&self, _: &u32, h: &usize, r: &usize, theta: &usize) -> f64 {
        let x = (h * 7919 + r * 104_729 + theta * 1_299_709) as u64;
        (x.wrapping_mul(0x9E37_79B9_7F4A_7C15) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn is_terminal(&self, _: &u32) -> bool {
        false
    }
    fn discount(&self) -> f64 {
        1.0
    }
    fn horizon(&self) -> Option<usize> {
        Some(self.horizon)
    }
}

/// The work reported by a solve that ran out of its work budget `limit`; 0 for a solve
/// refused before it started, because its lower bound was already past the limit (it did
/// no work at all).
fn work_needed<T>(e: Result<T>, limit: u64) -> f64 {
    match e {
        Err(Error::BudgetExceeded { what, needed, limit: l, setting: "Limits::with_work" }) if l == limit => {
            if what.contains("at least") {
                assert!(needed > limit as f64, "a bound refuses only past the limit: {needed}");
                0.0
            } else {
                needed
            }
        }
        Err(e) => panic!("expected the work budget of {limit}: {e}"),
        Ok(_) => panic!("expected the work budget of {limit}: Ok"),
    }
}

#[test]
fn class6_the_work_budget_holds_to_a_tenth_with_every_selection() {
    // Scrambled rewards, so that nothing is shared: the enumerated selection takes about
    // 2·10^6 evaluations of Q(π), about a thousand per belief. 0.2 counted a node's
    // evaluations when the node was done and an enumeration's when it ended, and stopped
    // at 1.5–2.7 times the limit; every evaluation is counted as it runs now.
    let game = CompiledGame::new(&Scrambled { nh: 4, nr: 4, nt: 3, horizon: 3 }).unwrap();
    let run = |limit: u64| Run::default().with_limits(Limits::default().with_work(limit).unwrap());
    for (selection, limit) in [
        (Selection::LiteralStart, 100),
        (Selection::UniformStart, 100),
        (Selection::PayoffDominant, 200),
        (Selection::Enumerated, 3_000),
        (Selection::Enumerated, 100_000),
    ] {
        let solver = ExactSolver::new(pedagogic(2.0)).with_selection(selection).unwrap();
        let needed = work_needed(solver.solve(&game, run(limit)), limit);
        assert!(needed > 0.0 && needed <= 1.1 * limit as f64, "{selection:?}: {needed} for {limit}");
        let literal = ExactSolver::new(HumanModel::literal(Boltzmann::new(2.0).unwrap()));
        // Past the lower bound (12 evaluations), so that the solve starts and is stopped.
        let needed = work_needed(literal.solve(&game, run(30)), 30);
        assert!(needed > 0.0 && needed <= 33.0, "literal: {needed}");
    }
    // The enumeration at the root, with the solver's values as its continuation.
    let enumeration = cirl::pedagogic::Enumeration::default();
    for limit in [3_000, 100_000] {
        let game = game.clone().with_limits(Limits::default().with_work(limit).unwrap());
        let solver = ExactSolver::new(pedagogic(2.0)).with_selection(Selection::Enumerated).unwrap();
        let needed = work_needed(solver.root_equilibria(&game, &enumeration), limit);
        assert!(needed <= 1.1 * limit as f64, "root equilibria: {needed} for {limit}");
    }
    // The grid solver, counted per grid point before.
    let grid = GridSolver::new(pedagogic(2.0)).with_selection(Selection::Enumerated).unwrap();
    let grid = grid.with_resolution(2).unwrap();
    let needed = work_needed(grid.solve(&game, run(20_000)), 20_000);
    assert!(needed <= 22_000.0, "grid: {needed}");
}

// 7. Misuse of the public API.

/// A robot that answers an action its state does not have.
struct Rogue(Belief);
impl Robot for Rogue {
    fn reset(&mut self, game: &dyn Model) -> Result<()> {
        self.0 = game.prior().clone();
        Ok(())
    }
    fn act(&mut self, _: &mut dyn Model, _: usize, _: StateId) -> Result<RobotActionId> {
        Ok(RobotActionId::new(999))
    }
    fn observe(&mut self, _: &dyn Model, _: usize, _: StateId, _: HumanActionId, _: StateId) -> Result<()> {
        Ok(())
    }
    fn belief(&self) -> &Belief {
        &self.0
    }
}

#[test]
fn class7_misuse_is_a_typed_error_never_a_clamp_or_a_panic() {
    let game = CompiledGame::new(&CountChefWorld::table1()).unwrap();
    let t = game.tables();
    let s0 = t.initial_state();
    // A robot with an action out of range.
    let mut human = humans::Literal::new(LiteralHuman::new(t, &Rational).unwrap());
    let e = closed_loop(&game, &mut Rogue(t.prior().clone()), &mut human, &vec![2, 0, 2], None, &mut seeded(1));
    assert!(matches!(e, Err(Error::IdOutOfRange { what: "robot action", index: 999, .. })), "{e:?}");
    // Short beliefs and likelihoods.
    let grid = SimplexGrid::new(2, 4).unwrap();
    assert!(matches!(grid.interpolate(&[1.0], &mut Vec::new()), Err(Error::LengthMismatch { .. })));
    let b = Belief::new(vec![0.5, 0.5]).unwrap();
    assert!(matches!(b.update(&[0.5]), Err(Error::LengthMismatch { .. })));
    assert!(matches!(b.update_or_keep(&[0.5, 0.5, 0.5]), Err(Error::LengthMismatch { .. })));
    // Turns past the horizon, unknown states.
    let lit = LiteralHuman::new(t, &Rational).unwrap();
    assert!(matches!(lit.policy(2, s0, RobotActionId::new(0)), Err(Error::IdOutOfRange { what: "turn", .. })));
    let grid = GridSolver::new(pedagogic(5.0)).with_resolution(2).unwrap().solve(&game, Run::default()).unwrap();
    let e = grid.interpolated(0, StateId::new(10_000), t.prior()).unwrap_err();
    assert!(matches!(e, Error::IdOutOfRange { what: "state", .. }), "{e}");
    // A rollout policy that answers out of range.
    let bad: Arc<cirl::solver::RolloutFn> =
        Arc::new(|_, _, _, _, _| ActionPair::new(RobotActionId::new(7), HumanActionId::new(0)));
    let p = Pomcp::new(pedagogic(5.0)).with_rollout(Rollout::Custom(bad)).with_budget(Budget::Simulations(10)).unwrap();
    assert!(matches!(
        p.search(&game, 0, game.tables().initial_state(), game.tables().prior(), Run::default()),
        Err(Error::IdOutOfRange { .. })
    ));
    // A belief robot on a policy of another game.
    let other = CompiledGame::new(&ChefWorld::paper()).unwrap();
    let sol = ExactSolver::new(HumanModel::pedagogic(Rational)).solve(&other, Run::default()).unwrap();
    let mut robot = BeliefRobot::new(sol);
    let mut human = humans::Literal::new(LiteralHuman::new(t, &Rational).unwrap());
    let e = closed_loop(&game, &mut robot, &mut human, &vec![2, 0, 2], None, &mut seeded(1));
    assert!(matches!(e, Err(Error::WrongGame { .. })), "{e:?}");
}

#[test]
fn class7_every_id_out_of_range_is_a_typed_error() {
    use cirl::eval::humans::SimulatedHuman;
    let game = CompiledGame::new(&CountChefWorld::table1()).unwrap();
    let t = game.tables();
    let (s0, b0) = (t.initial_state(), t.prior().clone());
    let far = StateId::new(1_000_000_000);
    let r0 = RobotActionId::new(0);
    let out = |e: Result<()>, what: &str| {
        assert!(matches!(&e, Err(Error::IdOutOfRange { what: w, .. }) if *w == what), "{what}: {e:?}");
    };
    // Plans: a far state, and a turn past the horizon (2), which 0.2 answered with Ok.
    let plans = PlanSolver::new(pedagogic(5.0)).solve(&game, Run::default()).unwrap();
    out(plans.best(0, far, &b0).map(drop), "state");
    assert_eq!(plans.best(2, s0, &b0).unwrap(), None); // the horizon: no plans, value 0
    out(plans.best(3, s0, &b0).map(drop), "turn");
    out(plans.plans(3, s0).map(drop), "turn");
    out(plans.value(usize::MAX, s0, &b0).map(drop), "turn");
    // The belief tree's lookup: 0.2 answered None.
    let tree = ExactSolver::new(pedagogic(5.0)).solve(&game, Run::default()).unwrap();
    assert_eq!(tree.lookup(0, s0, &b0).unwrap(), tree.root());
    out(tree.lookup(0, far, &b0).map(drop), "state");
    out(tree.lookup(3, s0, &b0).map(drop), "turn");
    let short = Belief::uniform(3).unwrap();
    assert!(matches!(tree.lookup(0, s0, &short), Err(Error::LengthMismatch { .. })));
    // A grid point past the grid: 0.2 panicked.
    out(SimplexGrid::new(4, 2).unwrap().point(10).map(drop), "grid point");
    // The uniform human checks the robot's action and the turn; the equilibrium human
    // the answer she is told of; the robots the state they are told the game moved to.
    let mut uniform = humans::Uniform;
    let g: &dyn cirl::game::TypedModel<CountChefWorld> = &&game;
    out(uniform.policy(g, 0, s0, RobotActionId::new(999)).map(drop), "robot action");
    out(uniform.policy(g, 2, s0, r0).map(drop), "turn");
    let mut eq = humans::Equilibrium::new(&tree, LiteralHuman::new(t, &Rational).unwrap());
    eq.reset(g, cirl::game::ObjectiveId::new(0)).unwrap();
    out(eq.observe(g, 0, s0, r0, HumanActionId::new(999), s0), "human action");
    let mut robot = BeliefRobot::new(&tree);
    robot.reset(&&game).unwrap();
    let a = robot.act(&mut &game, 0, s0).unwrap();
    out(robot.observe(&&game, 0, s0, HumanActionId::new(0), far), "state");
    let mut pomcp =
        cirl::solver::PomcpRobot::new(Pomcp::new(pedagogic(5.0)).with_budget(Budget::Simulations(20)).unwrap(), 1);
    pomcp.reset(&&game).unwrap();
    assert!(pomcp.act(&mut &game, 0, s0).is_ok());
    out(pomcp.observe(&&game, 0, s0, HumanActionId::new(0), far), "state");
    assert!(t.transition(s0, ActionPair::new(a, HumanActionId::new(0))).is_ok());
}

#[test]
fn class7_an_endless_episode_stops_at_the_budget() {
    // No horizon, no end, and max_turns = usize::MAX: the work budget ends it.
    let chain = Chain { discount: 0.5, ..Chain::one_state(None) };
    let limits = Limits::default().with_work(10_000).unwrap();
    let game = CompiledGame::with_options(&chain, CompileOptions::default().with_limits(limits)).unwrap();
    let planner = Pomcp::new(HumanModel::pedagogic(Rational)).with_budget(Budget::Simulations(1)).unwrap();
    let mut robot = cirl::solver::PomcpRobot::new(planner, 1);
    let mut human = humans::Uniform;
    let e = closed_loop(&game, &mut robot, &mut human, &0, Some(usize::MAX), &mut seeded(1)).unwrap_err();
    assert_eq!(budget_of(&e), Some("Limits::with_work"), "{e}");
}

/// A robot that always takes its first action and counts its turns.
struct Counting(Belief, usize);
impl Robot for Counting {
    fn reset(&mut self, game: &dyn Model) -> Result<()> {
        self.0 = game.prior().clone();
        Ok(())
    }
    fn act(&mut self, _: &mut dyn Model, _: usize, _: StateId) -> Result<RobotActionId> {
        self.1 += 1;
        Ok(RobotActionId::new(0))
    }
    fn observe(&mut self, _: &dyn Model, _: usize, _: StateId, _: HumanActionId, _: StateId) -> Result<()> {
        Ok(())
    }
    fn belief(&self) -> &Belief {
        &self.0
    }
}

/// One state that loops for ever, whose state is a wide value (128 bytes): an episode's
/// step is much larger than its record in ids.
#[derive(Debug)]
struct Wide;
impl CirlGame for Wide {
    type State = [u64; 16];
    type HumanAction = usize;
    type RobotAction = usize;
    type Objective = usize;
    type Reward = f64;
    fn initial_state(&self) -> [u64; 16] {
        [7; 16]
    }
    fn objectives(&self) -> Vec<usize> {
        vec![0, 1]
    }
    fn prior(&self) -> Vec<f64> {
        vec![0.5, 0.5]
    }
    fn human_actions(&self, _: &[u64; 16]) -> Vec<usize> {
        vec![0, 1]
    }
    fn robot_actions(&self, _: &[u64; 16]) -> Vec<usize> {
        vec![0]
    }
    fn transition(&self, s: &[u64; 16], _: &usize, _: &usize) -> Vec<([u64; 16], f64)> {
        vec![(*s, 1.0)]
    }
    fn reward(&self, _: &[u64; 16], _: &usize, _: &usize, _: &usize) -> f64 {
        1.0
    }
    fn discount(&self) -> f64 {
        0.5
    }
    fn horizon(&self) -> Option<usize> {
        None
    }
}

#[test]
fn class7_an_endless_episode_counts_its_steps_before_they_grow() {
    // No horizon, no end, max_turns = usize::MAX and a memory budget of 1 MiB: the episode
    // stops with the memory budget before its list of steps grows past it. 0.2 counted
    // each turn at the size of its record in ids (128 bytes), not of the step it keeps
    // (two 128-byte states), and let the list double past the budget.
    let limit = 1 << 20;
    let limits = Limits::default().with_memory(limit).unwrap();
    let game = CompiledGame::with_options(&Wide, CompileOptions::default().with_limits(limits)).unwrap();
    let mut robot = Counting(game.tables().prior().clone(), 0);
    let e = closed_loop(&game, &mut robot, &mut humans::Uniform, &0, Some(usize::MAX), &mut seeded(1)).unwrap_err();
    let Error::BudgetExceeded { what, needed, setting: "Limits::with_memory", .. } = e else { panic!("{e}") };
    assert_eq!(what, "bytes of an episode's steps");
    assert!(needed > limit as f64, "{needed}");
    // What was held: the list at the capacity it had (the turns played rounded up to a
    // power of two) and each step's belief.
    let turns = robot.1;
    let step = std::mem::size_of::<cirl::game::EpisodeStep<Wide>>();
    let held = turns.next_power_of_two() * step + turns * 2 * std::mem::size_of::<(usize, f64)>();
    assert!(held <= limit as usize, "{turns} turns: {held} bytes");
}

// 8. The `.pomdp` reader.

#[test]
fn class8_reader_counts_and_small_files_that_ask_for_much() {
    let head = |states: &str| format!("discount: 0.9\nstates: {states}\nactions: 1\nobservations: 1\n");
    // A count of usize::MAX, and one that does not fit usize.
    for n in ["18446744073709551615", "99999999999999999999999"] {
        let e =
            Pomdp::parse(&(head(n) + "T: * identity\nO: * uniform\n"), &cirl::limits::Limits::default()).unwrap_err();
        assert!(matches!(e, Error::BudgetExceeded { .. } | Error::Parse { line: 2, .. }), "{n}: {e}");
    }
    // A count of 0 with a matrix used to divide by zero.
    let e = Pomdp::parse(&(head("0") + "T: * 1.0\nO: * uniform\n"), &cirl::limits::Limits::default()).unwrap_err();
    assert!(matches!(e, Error::Parse { line: 2, .. }), "{e}");
    // 98 bytes, 40 000 states, an identity: 40 000 entries, not 1.6·10^9.
    let text = head("40000") + "start: uniform\nT: 0 identity\nO: * uniform\n";
    let p = Pomdp::parse(&text, &cirl::limits::Limits::default()).unwrap();
    assert_eq!(p.transitions[0][39_999], vec![(39_999, 1.0)]);
    // 3000 states, uniform T and O, and a reward that depends on the observation: the
    // expected rewards take one pass, R(s, a) = Σ_s' T·O(o0 | s')·1 = 1.
    let text = "discount: 0.9\nstates: 3000\nactions: 1\nobservations: 2\nT: * uniform\nO: * : * : 0 1.0\nR: * : * : * : 0 1.0\n";
    let p = Pomdp::parse(text, &cirl::limits::Limits::default()).unwrap();
    assert!(p.reward[0].iter().all(|&r| (r - 1.0).abs() < 1e-9), "{:?}", &p.reward[0][..3]);
    // Uniform tables too large for the budget are refused before they are built.
    let text = "discount: 0.9\nstates: 100000\nactions: 1\nobservations: 1\nT: * uniform\nO: * uniform\n";
    assert!(matches!(Pomdp::parse(text, &cirl::limits::Limits::default()), Err(Error::BudgetExceeded { .. })));
}

#[test]
fn class8_wildcard_reward_lines_are_charged_for_every_pair_they_write() {
    // 2000 states × 50 actions and 2000 lines `R: * : * : * : *`: each writes 10^5
    // rewards, 2·10^8 in all; under a work limit of 10^6 the reader stops at the 10th
    // line (0.2 charged each line one step and accepted the file).
    let mut text = String::from("discount: 0.9\nstates: 2000\nactions: 50\nobservations: 1\n");
    for _ in 0..2000 {
        text.push_str("R: * : * : * : * 1.0\n");
    }
    text.push_str("T: * identity\nO: * uniform\n");
    let limits = Limits::default().with_work(1_000_000).unwrap();
    let e = Pomdp::parse(&text, &limits).unwrap_err();
    let Error::BudgetExceeded { what, needed, .. } = e else { panic!("{e}") };
    assert_eq!(what, "entries of the .pomdp model (reader)");
    assert!(needed <= 1_000_000.0 + 100_001.0, "{needed}");
    // One such line is well inside the budget, and sets every reward.
    let one = "discount: 0.9\nstates: 2000\nactions: 50\nobservations: 1\nR: * : * : * : * 1.0\n\
               T: * identity\nO: * uniform\n";
    let p = Pomdp::parse(one, &limits).unwrap();
    assert!(p.reward.iter().flatten().all(|&r| r == 1.0));
}

#[test]
fn class8_names_keywords_and_repeats_are_checked_with_their_line() {
    let good = "discount: 0.9\nvalues: reward\nstates: a b\nactions: 1\nobservations: 1\nstart: 0.5 0.5\nT: * identity\nO: * uniform\n";
    assert!(Pomdp::parse(good, &cirl::limits::Limits::default()).is_ok());
    let cases = [
        ("states: a b", "states: a a", 3),
        ("states: a b", "states: a 7", 3),
        ("states: a b", "states: a start", 3),
        ("states: a b", "states: a T", 3),
        ("states: a b", "states: a *", 3),
        ("start: 0.5 0.5", "strat: 0.5 0.5", 6),
        ("values: reward", "value: reward", 2),
        ("O: * uniform", "O: * uniform\nQ: * : * : * 1.0", 9),
        ("discount: 0.9", "discount: 0.9\ndiscount: 0.8", 2),
    ];
    for (from, to, line) in cases {
        let text = good.replace(from, to);
        match Pomdp::parse(&text, &cirl::limits::Limits::default()) {
            Err(Error::Parse { line: l, .. }) => assert_eq!(l, line, "{to}"),
            other => panic!("{to}: {other:?}"),
        }
    }
}

// 9. The front end's work limits are the library's: a POMCP budget past the work limit
// fails at once (the front end's exit codes are checked in `.ci/run`).

#[test]
fn class9_a_simulation_count_past_the_work_budget_fails_at_once() {
    let game = CompiledGame::new(&CountChefWorld::table1()).unwrap();
    let p = Pomcp::new(pedagogic(5.0)).with_budget(Budget::Simulations(1_000_000_000_000_000)).unwrap();
    let e = p.search(&game, 0, game.tables().initial_state(), game.tables().prior(), Run::default()).unwrap_err();
    assert_eq!(budget_of(&e), Some("Limits::with_work"), "{e}");
    // The grid at resolution 10^6 over four objectives, and 2^64 − 1 belief points.
    let e =
        GridSolver::new(pedagogic(5.0)).with_resolution(1_000_000).unwrap().solve(&game, Run::default()).unwrap_err();
    assert!(budget_of(&e).is_some(), "{e}");
    let e = PointBasedSolver::new(pedagogic(5.0))
        .with_points(usize::MAX)
        .unwrap()
        .solve(&game, Run::default())
        .unwrap_err();
    assert!(budget_of(&e).is_some(), "{e}");
}

#[test]
fn keeping_every_node_counts_on_the_memory_budget() {
    // Seed ChefWorld at horizon 7: the lean solve fits in 32 MiB; keeping every visited
    // belief (about a million at the last turn) does not, and says so instead of growing.
    let limits = Limits::default().with_memory(32 << 20).unwrap();
    let opts = CompileOptions::default().with_limits(limits);
    let game = CompiledGame::with_options(&ChefWorld::paper().with_horizon(7).unwrap(), opts).unwrap();
    let human = HumanModel::pedagogic(Boltzmann::new(5.0).unwrap());
    assert!(ExactSolver::new(human.clone()).solve(&game, Run::default()).is_ok());
    let all = ExactSolver::new(human).with_storage(cirl::solver::NodeStorage::All).solve(&game, Run::default());
    assert!(matches!(all, Err(Error::BudgetExceeded { setting: "Limits::with_memory", .. })), "{all:?}");
}

#[cfg(all(feature = "spec", unix))]
#[test]
fn class8_only_regular_files_are_read_and_never_past_the_cap() {
    use cirl::spec::file::{self, read_text};
    // A FIFO with no writer would block an open for reading; a device never ends.
    let dir = std::env::temp_dir().join(format!("cirl-hostile-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let fifo = dir.join("game.json");
    let _ = std::fs::remove_file(&fifo);
    let made = std::process::Command::new("mkfifo").arg(&fifo).status();
    assert!(made.is_ok_and(|s| s.success()), "mkfifo {fifo:?}");
    let e = file::load(fifo.to_str().unwrap()).unwrap_err();
    assert!(e.message.contains("not a regular file"), "{e}");
    for path in ["/dev/zero", "/dev/null"] {
        assert!(read_text(path, 1 << 20).unwrap_err().contains("not a regular file"), "{path}");
    }
    let e = read_text(dir.to_str().unwrap(), 1 << 20).unwrap_err();
    assert!(e.contains("is a directory"), "{e}");
    // A regular file over the cap, and one that is not UTF-8.
    let big = dir.join("big.json");
    std::fs::write(&big, vec![b' '; 2000]).unwrap();
    assert!(read_text(big.to_str().unwrap(), 1000).unwrap_err().contains("more than the 1000 bytes"));
    std::fs::write(&big, [0xff, 0xfe]).unwrap();
    assert!(read_text(big.to_str().unwrap(), 1000).unwrap_err().contains("not UTF-8"));
    assert!(read_text("no/such/file.json", 1000).unwrap_err().contains("cannot read the file"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[cfg(feature = "spec")]
#[test]
fn class8_a_short_file_that_asks_for_huge_tables_is_refused_before_they_are_built() {
    // One state, 3000 × 3000 actions and 200 objectives: 1.8·10^9 rewards (14 GB) from a
    // file of about 100 KB.
    let names = |p: &str, n: usize| (0..n).map(|i| format!("\"{p}{i}\"")).collect::<Vec<_>>().join(",");
    let text = format!(
        "{{\"format\": \"cirl-game/1\", \"objectives\": [{}], \"discount\": 0.9, \"horizon\": 1, \
         \"states\": [{{\"name\": \"s\", \"human_actions\": [{}], \"robot_actions\": [{}], \"next\": \"s\"}}]}}",
        names("o", 200),
        names("h", 3000),
        names("r", 3000)
    );
    let Err(e) = cirl::spec::file::parse("huge.json", &text) else { panic!("the huge game was accepted") };
    assert_eq!(e.path, "$.states[0].robot_actions", "{e}");
    assert!(e.message.contains("bytes budget"), "{e}");
}

/// A user's model whose listed transitions have no probabilities: the tables of Table 1,
/// with `transition` broken.
struct NoProbabilities<'a>(&'a cirl::game::Tables);

impl Model for NoProbabilities<'_> {
    fn num_objectives(&self) -> usize {
        self.0.num_objectives()
    }
    fn prior(&self) -> &Belief {
        self.0.prior()
    }
    fn discount(&self) -> f64 {
        self.0.discount()
    }
    fn horizon(&self) -> Option<usize> {
        self.0.horizon()
    }
    fn limits(&self) -> Limits {
        Limits::default()
    }
    fn initial_state(&self) -> StateId {
        self.0.initial_state()
    }
    fn is_terminal(&self, s: StateId) -> Result<bool> {
        self.0.is_terminal(s)
    }
    fn expand(&mut self, s: StateId) -> Result<(usize, usize)> {
        self.num_actions(s)
    }
    fn num_actions(&self, s: StateId) -> Result<(usize, usize)> {
        Ok((self.0.num_robot_actions(s)?, self.0.num_human_actions(s)?))
    }
    fn read(&mut self, _: StateId, _: ActionPair) -> Result<()> {
        Ok(())
    }
    fn reward(&self, s: StateId, pair: ActionPair, theta: cirl::game::ObjectiveId) -> Result<f64> {
        self.0.reward(s, pair, theta)
    }
    fn transition(&self, s: StateId, pair: ActionPair) -> Result<Option<(&[StateId], &[f64])>> {
        Ok(Some((self.0.transition(s, pair)?.0, &[])))
    }
}

#[test]
fn class7_a_users_model_with_mismatched_transitions_is_an_error_not_a_panic() {
    let game = CompiledGame::new(&CountChefWorld::table1()).unwrap();
    let mut model = NoProbabilities(game.tables());
    let s0 = model.initial_state();
    let pair = ActionPair::new(RobotActionId::new(0), HumanActionId::new(0));
    let e = model.sample_next(s0, pair, &mut seeded(0)).unwrap_err();
    assert!(matches!(e, Error::LengthMismatch { what: "transition probabilities", expected: 1, found: 0 }), "{e}");
    let b0 = game.tables().prior().clone();
    let planner =
        Pomcp::new(HumanModel::pedagogic(Rational)).with_literal_prior(0.0).unwrap().with_rollout(Rollout::Uniform);
    let e = planner.search(&mut model, 0, s0, &b0, Run::default()).unwrap_err();
    assert!(matches!(e, Error::LengthMismatch { what: "transition probabilities", .. }), "{e}");
}

#[test]
fn class7_action_lookups_and_subgames_refuse_a_state_out_of_range() {
    // 0.3's first cut answered None (not an action of the state) and Ok(None) (no subgame)
    // for a state that does not exist.
    let game = CompiledGame::new(&CountChefWorld::table1()).unwrap();
    let far = StateId::new(1_000_000);
    assert!(matches!(game.human_action_id(far, &CountAction::Wait), Err(Error::IdOutOfRange { what: "state", .. })));
    assert!(matches!(game.robot_action_id(far, &CountAction::Wait), Err(Error::IdOutOfRange { what: "state", .. })));
    let s0 = game.tables().initial_state();
    assert_eq!(game.human_action_id(s0, &CountAction::Wait).unwrap(), Some(cirl::game::HumanActionId::new(0)));
    assert!(matches!(Model::subgame(&&game, far, 0), Err(Error::IdOutOfRange { .. })));
    assert!(matches!(Model::subgame(&&game, s0, 0), Ok(None)));
}
