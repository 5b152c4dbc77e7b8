//! Statistical tests of the adapted POMCP against the exact solver (several seeds, one
//! band each).

mod common;

use std::sync::Arc;

use cirl::Error;
use cirl::belief::Belief;
use cirl::domains::{ChefWorld, CountChefWorld};
use cirl::game::{ActionPair, HumanActionId, RobotActionId, Tables};
use cirl::human::{HumanKind, HumanModel};
use cirl::prelude::{Solution, Solver};
use cirl::solver::Run;
use cirl::solver::{Budget, ExactSolver, Pomcp, Progress, Rollout, Status};
use common::{human, pedagogic, search_bits, tables};

/// How far a search's estimate may lie from the exact value.
#[derive(Clone, Copy)]
enum Band {
    /// Within `z` standard errors on both sides.
    Z(f64),
    /// Below the exact value by at most this fraction of it, above it by at most 4 SE.
    Low(f64),
}

/// Runs `seeds` searches and checks, for each, that the chosen action is the exact
/// solver's and that the estimate lies in `band` around the exact value.
fn check(t: &Arc<Tables>, h: HumanModel, c: f64, sims: u64, seeds: u64, band: Band) {
    let exact = ExactSolver::new(h.clone()).solve(t, Run::default()).unwrap();
    let want = exact.node(exact.root().unwrap()).unwrap().robot_action;
    let v = exact.expected_value();
    for seed in 0..seeds {
        let s = Pomcp::new(h.clone())
            .with_exploration(c)
            .unwrap()
            .with_budget(Budget::Simulations(sims))
            .unwrap()
            .with_seed(seed)
            .search(&**t, 0, t.initial_state(), t.prior(), Run::default())
            .unwrap();
        assert_eq!(s.robot_action, want, "seed {seed}: POMCP chose {} ({:?})", s.robot_action, s.actions);
        let se = s.std_error.unwrap();
        let dz = (s.value - v) / se;
        let ok = match band {
            Band::Z(z) => dz.abs() <= z,
            Band::Low(rel) => s.value >= v * (1.0 - rel) && dz <= 4.0,
        };
        assert!(ok, "seed {seed}: {} ± {se} vs exact {v} (z = {dz:.2})", s.value);
        assert!(se < 2e-3, "seed {seed}: the interval is informative");
        assert_eq!(s.termination().status, Status::BudgetReached);
    }
}

#[test]
fn on_table1_pomcp_finds_the_exact_action_and_value() {
    // Table 1 configuration, pedagogic human, β = 5: exact value 0.9727 (the paper's cell),
    // robot action 3 (add ingredient 2) by a margin of 0.24.
    //
    // POMCP's root mean is biased low here: from the method (16 seeds, 500 000
    // simulations, c = 0.5) the z-scores against the exact value average −2.0, worst −4.7,
    // and every estimate is within 0.17 % below the exact value (docs/performance.md). A
    // 4-standard-error band on both sides would fail for a quarter of the seeds, so the
    // test checks the action, a 0.25 % band below, and no overestimate beyond 4 SE.
    let t = tables(&CountChefWorld::table1());
    check(&t, pedagogic(5.0), 0.5, 500_000, 8, Band::Low(2.5e-3));
}

#[test]
fn on_seed_chefworld_at_horizon_3_pomcp_finds_the_exact_action_and_value() {
    // Literal human, β = 1: exact value 0.5177, robot action 3 (slice bread) by 0.058.
    let t = tables(&ChefWorld::paper().with_horizon(3).unwrap());
    check(&t, human(HumanKind::Literal, 1.0), 1.0, 300_000, 4, Band::Z(4.0));
}

#[test]
fn the_same_seed_gives_the_same_tree() {
    let t = tables(&ChefWorld::paper().with_horizon(3).unwrap());
    let p = Pomcp::new(pedagogic(2.0)).with_budget(Budget::Simulations(5000)).unwrap();
    let a = p.clone().with_seed(11).search(&*t, 0, t.initial_state(), t.prior(), Run::default()).unwrap();
    let b = p.clone().with_seed(11).search(&*t, 0, t.initial_state(), t.prior(), Run::default()).unwrap();
    assert_eq!(a, b);
    let c = p.with_seed(12).search(&*t, 0, t.initial_state(), t.prior(), Run::default()).unwrap();
    assert_ne!(a, c, "another seed, another tree");
}

#[test]
fn rollouts_budgets_and_progress() {
    let t = tables(&CountChefWorld::table1());
    let base = Pomcp::new(pedagogic(f64::INFINITY)).with_budget(Budget::Simulations(2000)).unwrap();
    let wait = ActionPair::new(RobotActionId::new(0), HumanActionId::new(0));
    for r in [Rollout::None, Rollout::Uniform, Rollout::Literal, Rollout::custom(move |_, _, _, _, _| wait)] {
        let s = base.clone().with_rollout(r).search(&*t, 0, t.initial_state(), t.prior(), Run::default()).unwrap();
        assert_eq!(s.simulations, 2000);
        assert!(s.value.is_finite() && s.tree_nodes > 0);
    }
    // A custom rollout with an action the state does not have is an error, not a clamp.
    let bad = ActionPair::new(RobotActionId::new(99), HumanActionId::new(0));
    let e = base.clone().with_rollout(Rollout::custom(move |_, _, _, _, _| bad)).search(
        &*t,
        0,
        t.initial_state(),
        t.prior(),
        Run::default(),
    );
    assert!(matches!(e, Err(Error::IdOutOfRange { what: "robot action", index: 99, .. })), "{e:?}");
    // A time budget stops; the observer sees every interval and the end.
    let p = base.clone().with_budget(Budget::Time(std::time::Duration::from_millis(20))).unwrap();
    let mut calls = 0;
    let s = p
        .search(&*t, 0, t.initial_state(), t.prior(), Run::default().with_observer(&mut |_: &Progress| calls += 1))
        .unwrap();
    assert!(s.simulations > 0 && calls as u64 == s.simulations / 1000 + 1);
    // The window holds the second half of a simulation budget.
    let s = base.search(&*t, 0, t.initial_state(), t.prior(), Run::default()).unwrap();
    assert_eq!(s.actions.iter().map(|a| a.window).sum::<u64>(), 1000);
}

#[test]
fn bad_input_is_a_typed_error() {
    let t = tables(&CountChefWorld::table1());
    let p = Pomcp::new(pedagogic(f64::INFINITY));
    assert!(matches!(
        p.clone().with_budget(Budget::Simulations(0)),
        Err(Error::InvalidParameter { name: "budget", .. })
    ));
    assert!(matches!(p.clone().with_exploration(f64::INFINITY), Err(Error::InvalidParameter { .. })));
    let s0 = t.initial_state();
    let two = Belief::uniform(2).unwrap();
    assert!(matches!(p.search(&*t, 0, s0, &two, Run::default()), Err(Error::LengthMismatch { .. })));
    assert!(matches!(Belief::new(vec![0.5; 4]), Err(Error::NotADistribution { .. })));
    assert!(matches!(p.search(&*t, 2, s0, t.prior(), Run::default()), Err(Error::OutsideStateSpace { .. })));
    let ruined = t.states().find(|&s| t.is_terminal(s).unwrap()).unwrap();
    assert!(matches!(p.search(&*t, 0, ruined, t.prior(), Run::default()), Err(Error::OutsideStateSpace { .. })));
}

/// The subgame of `game` below `state` at `turn`, through a generative game.
fn subgame_of<'a, G: cirl::game::CirlGame>(
    game: &'a G,
    state: &G::State,
    turn: usize,
) -> cirl::Result<cirl::game::CompiledGame<&'a G>> {
    let mut lazy = cirl::game::GenerativeGame::new(game)?;
    let s = lazy.discover(state)?;
    lazy.subgame(s, turn)
}

#[test]
fn a_search_on_the_subgame_is_the_search_on_the_whole_game() {
    use cirl::game::{CirlGame, CompiledGame, Views};
    // The authors' recipes with up to 6 of each ingredient: 16,808 states in all.
    let recipes = vec![vec![0, 0, 2, 2, 0], vec![0, 2, 0, 2, 0]];
    let w = CountChefWorld::new(5, 6, recipes, 2).unwrap().with_discount(0.95, Some(2)).unwrap();
    let whole = CompiledGame::new(&w).unwrap();
    let t = whole.tables();
    let local = subgame_of(&w, &w.initial_state(), 0).unwrap();
    let l = local.tables();
    // Two turns reach the count vectors with at most four ingredients: C(4 + 5, 5).
    assert_eq!((t.num_states(), l.num_states()), (16_808, 126));
    let b = Belief::new(vec![0.3, 0.7]).unwrap();
    for model in [pedagogic(5.0), pedagogic(f64::INFINITY), human(HumanKind::Literal, 2.0)] {
        let p = Pomcp::new(model).with_budget(Budget::Simulations(5000)).unwrap().with_seed(4);
        let full = p.search(&**t, 0, t.initial_state(), &b, Run::default()).unwrap();
        let part = p.search(&**l, 0, l.initial_state(), &b, Run::default()).unwrap();
        assert_eq!(search_bits(&full), search_bits(&part));
        // From a state of turn 1: the local game rooted there, at its turn 0.
        let pair = ActionPair::new(RobotActionId::new(2), HumanActionId::new(3));
        let s1 = t.transition(t.initial_state(), pair).unwrap().0[0];
        let local1 = subgame_of(&w, whole.state(s1).unwrap(), 1).unwrap();
        let l1 = local1.tables();
        assert_eq!(l1.horizon(), Some(1));
        let full = p.search(&**t, 1, s1, &b, Run::default()).unwrap();
        let part = p.search(&**l1, 0, l1.initial_state(), &b, Run::default()).unwrap();
        assert_eq!(search_bits(&full), search_bits(&part));
    }
    // The exact solver too: seed ChefWorld from the initial state.
    let seed = ChefWorld::paper().with_horizon(4).unwrap();
    let (whole, local) = (CompiledGame::new(&seed).unwrap(), subgame_of(&seed, &seed.initial_state(), 0).unwrap());
    let solver = ExactSolver::new(pedagogic(5.0));
    let (a, b) = (solver.solve(&whole, Run::default()).unwrap(), solver.solve(&local, Run::default()).unwrap());
    assert_eq!(a.expected_value().to_bits(), b.expected_value().to_bits());
    // Bad turns and stationary games are errors.
    assert!(matches!(subgame_of(&seed, &seed.initial_state(), 4), Err(Error::InvalidParameter { name: "turn", .. })));
    let stationary = CountChefWorld::table1().with_discount(0.9, None).unwrap();
    assert!(matches!(subgame_of(&stationary, &stationary.initial_state(), 0), Err(Error::MissingHorizon { .. })));
}

#[test]
fn pomcp_runs_on_a_game_too_large_to_compile_from_its_subgame() {
    use cirl::game::{CirlGame, CompiledGame};
    // 8 ingredients, up to 20 of each: 21^8 ≈ 3.8·10^10 states.
    let recipes = vec![vec![2, 0, 2, 0, 1, 0, 0, 3], vec![0, 2, 1, 0, 0, 4, 1, 0]];
    let big = CountChefWorld::new(8, 20, recipes, 2).unwrap();
    let options = cirl::game::CompileOptions::default().with_max_states(100_000);
    let e = CompiledGame::with_options(&big, options).unwrap_err();
    assert_eq!(e, Error::TooManyStates { limit: 100_000 });
    let local = subgame_of(&big, &big.initial_state(), 0).unwrap();
    let l = local.tables();
    let p = Pomcp::new(pedagogic(5.0)).with_budget(Budget::Simulations(3000)).unwrap();
    let s = p.search(&**l, 0, l.initial_state(), l.prior(), Run::default()).unwrap();
    assert_eq!(s.simulations, 3000);
    // Two turns cannot finish either recipe (each needs more than four ingredients).
    assert!(s.value.abs() < 1e-12, "{}", s.value);
}
