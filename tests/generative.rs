//! POMCP on a game discovered as the search reaches it (`GenerativeGame`,
//! `Pomcp::search` on it): the same search as on the compiled game, up to the
//! renaming of the states; games that cannot be compiled; and every error.

mod common;

use cirl::Error;
use cirl::belief::Belief;
use cirl::domains::{ChefWorld, CountChefWorld};
use cirl::game::{
    ActionPair, CirlGame, CompileOptions, CompiledGame, GenerativeGame, HumanActionId, Model, RobotActionId, StateId,
    Views,
};
use cirl::human::{HumanKind, HumanModel};
use cirl::limits::Limits;
use cirl::solver::Run;
use cirl::solver::{Budget, Pomcp, Rollout, Search};
use common::{Toy, human, pedagogic, search_bits};

/// A planner that needs no literal table.
fn planner(model: HumanModel, rollout: Rollout, seed: u64, sims: u64) -> Pomcp {
    Pomcp::new(model)
        .with_rollout(rollout)
        .with_literal_prior(0.0)
        .unwrap()
        .with_budget(Budget::Simulations(sims))
        .unwrap()
        .with_seed(seed)
}

/// The generative search from `(t, state, b)` equals the compiled one in every reported
/// bit, and so do the posteriors at every child of the chosen action, matched by the
/// user's state. Returns how many children had a posterior.
fn same_search<G: CirlGame, L: CirlGame<State = G::State, RobotAction = G::RobotAction>>(
    p: &Pomcp,
    whole: &CompiledGame<G>,
    lazy: &mut GenerativeGame<L>,
    t: usize,
    s: StateId,
    b: &Belief,
) -> usize {
    let tables = whole.tables();
    let full = p.search(&**tables, t, s, b, Run::default()).unwrap();
    let state = whole.state(s).unwrap().clone();
    let root = lazy.discover(&state).unwrap();
    let part = p.search(&mut *lazy, t, root, b, Run::default()).unwrap();
    assert_eq!(search_bits(&full), search_bits(&part));
    assert_eq!(whole.robot_action(s, full.robot_action).unwrap(), lazy.robot_action(root, part.robot_action).unwrap());
    let mut children = 0;
    for h in 0..tables.num_human_actions(s).unwrap() {
        let h = HumanActionId::new(h);
        for &next in tables.transition(s, ActionPair::new(full.robot_action, h)).unwrap().0 {
            let renamed = lazy.state_id(whole.state(next).unwrap());
            let found = full.posterior(h, next);
            assert_eq!(found, renamed.and_then(|n| part.posterior(h, n)));
            children += usize::from(found.is_some());
        }
    }
    children
}

/// Expands `s` and reads `pair`'s listed transition, by hand.
fn read<G: CirlGame>(
    lazy: &mut GenerativeGame<G>,
    s: StateId,
    pair: ActionPair,
) -> cirl::Result<(Vec<StateId>, Vec<f64>)> {
    lazy.expand(s)?;
    lazy.read(s, pair)?;
    match lazy.transition(s, pair)? {
        Some((next, p)) => Ok((next.to_vec(), p.to_vec())),
        None => Err(lazy.sample_next(s, pair, &mut cirl::eval::seeded(0)).unwrap_err()),
    }
}

fn searches() -> Vec<Pomcp> {
    let mut v = Vec::new();
    for (i, model) in [pedagogic(5.0), pedagogic(1.0), pedagogic(f64::INFINITY), human(HumanKind::Pedagogic, 2.5)]
        .into_iter()
        .enumerate()
    {
        for (j, rollout) in [Rollout::Uniform, Rollout::None].into_iter().enumerate() {
            v.push(planner(model.clone(), rollout, (3 * i + j) as u64, 1500));
        }
    }
    v
}

#[test]
fn a_generative_search_is_the_compiled_search_up_to_renaming() {
    let seed = ChefWorld::paper().with_horizon(4).unwrap();
    let toy = Toy { horizon: Some(4), ..Toy::default() };
    let stationary_toy = Toy { horizon: None, discount: 0.9, ..Toy::default() };
    let table1 = CountChefWorld::table1();
    // A stationary game: searched to the depth where γ^d < 10^-3.
    let stationary = CountChefWorld::table1().with_discount(0.9, None).unwrap();
    let mut children = 0;
    for p in searches() {
        let whole = CompiledGame::new(&seed).unwrap();
        let mut lazy = GenerativeGame::new(&seed).unwrap();
        let t = whole.tables();
        children += same_search(&p, &whole, &mut lazy, 0, t.initial_state(), t.prior());
        let whole = CompiledGame::new(&toy).unwrap();
        let mut lazy = GenerativeGame::new(toy.clone()).unwrap(); // owned, not borrowed
        let b = Belief::new(vec![0.2, 0.8]).unwrap();
        children += same_search(&p, &whole, &mut lazy, 0, whole.tables().initial_state(), &b);
        let whole = CompiledGame::new(&stationary_toy).unwrap();
        let mut lazy = GenerativeGame::new(&stationary_toy).unwrap();
        children += same_search(&p, &whole, &mut lazy, 0, whole.tables().initial_state(), &b);
        for game in [&table1, &stationary] {
            let whole = CompiledGame::new(game).unwrap();
            let mut lazy = GenerativeGame::new(game).unwrap();
            let t = whole.tables();
            children += same_search(&p, &whole, &mut lazy, 0, t.initial_state(), t.prior());
        }
    }
    // The posteriors below the chosen actions were compared too, not only the roots.
    assert!(children > 100, "{children}");
}

#[test]
fn the_cache_carries_over_between_searches_without_changing_them() {
    // The authors' recipes with up to 6 of each ingredient: 16,808 states in all.
    let recipes = vec![vec![0, 0, 2, 2, 0], vec![0, 2, 0, 2, 0]];
    let w = CountChefWorld::new(5, 6, recipes, 2).unwrap().with_discount(0.95, Some(3)).unwrap();
    let whole = CompiledGame::new(&w).unwrap();
    let t = whole.tables();
    assert_eq!(t.num_states(), 16_808);
    let b = Belief::new(vec![0.3, 0.7]).unwrap();
    let p = planner(pedagogic(5.0), Rollout::Uniform, 9, 3000);
    let mut lazy = GenerativeGame::new(&w).unwrap();
    same_search(&p, &whole, &mut lazy, 0, t.initial_state(), &b);
    let after_root = lazy.num_expanded();
    // Three turns reach the 462 count vectors with at most six ingredients, C(6 + 5, 5),
    // which the subgame compiles. The search stands only on states of turns 0–2, the
    // 126 vectors with at most four, C(4 + 5, 5); the others are at most discovered.
    let local = lazy.subgame(lazy.initial_state(), 0).unwrap();
    assert_eq!(local.tables().num_states(), 462);
    assert!(after_root <= 126, "expanded {after_root}");
    assert!(lazy.num_states() <= 462);
    // A search from a state of turn 1, on the same cache and on a fresh one: the same.
    let pair = ActionPair::new(RobotActionId::new(2), HumanActionId::new(3));
    let s1 = t.transition(t.initial_state(), pair).unwrap().0[0];
    same_search(&p, &whole, &mut lazy, 1, s1, &b);
    assert!(lazy.num_expanded() >= after_root);
    let mut fresh = GenerativeGame::new(&w).unwrap();
    same_search(&p, &whole, &mut fresh, 1, s1, &b);
    assert!(fresh.num_expanded() <= lazy.num_expanded());
    // A state discovered by hand, not by a search, before any search reaches it.
    let far = whole.state(StateId::new(t.num_states() - 1)).unwrap().clone();
    let id = fresh.discover(&far).unwrap();
    assert_eq!(fresh.state(id).unwrap(), &far);
    assert!(!fresh.is_expanded(id).unwrap());
    assert_eq!(fresh.robot_actions(id).unwrap().len(), 0);
}

#[test]
fn generative_pomcp_runs_on_games_that_cannot_be_compiled() {
    // 8 ingredients, up to 20 of each: 21^8 ≈ 3.8·10^10 states.
    let recipes = vec![vec![2, 0, 2, 0, 1, 0, 0, 3], vec![0, 2, 1, 0, 0, 4, 1, 0]];
    let big = CountChefWorld::new(8, 20, recipes, 2).unwrap().with_discount(1.0, Some(3)).unwrap();
    let options = CompileOptions::default().with_max_states(100_000);
    assert_eq!(CompiledGame::with_options(&big, options).unwrap_err(), Error::TooManyStates { limit: 100_000 });
    // Its subgame from s0 at horizon 3 compiles C(6 + 8, 8) = 3,003 states, and its
    // search is the generative one, which reads far fewer.
    let mut lazy = GenerativeGame::with_options(&big, options).unwrap();
    let local = lazy.subgame(lazy.initial_state(), 0).unwrap();
    assert_eq!(local.tables().num_states(), 3003);
    let p = planner(pedagogic(5.0), Rollout::Uniform, 1, 2000);
    same_search(&p, &local, &mut lazy, 0, local.tables().initial_state(), local.tables().prior());
    assert!(lazy.num_expanded() < 1000, "{}", lazy.num_expanded());

    // A walk without end and without a horizon: state k leads to k + 1, so no state
    // limit holds all of it.
    let endless = Toy { endless: true, horizon: None, discount: 0.9, ..Toy::default() };
    let options = CompileOptions::default().with_max_states(10_000);
    assert_eq!(CompiledGame::with_options(&endless, options).unwrap_err(), Error::TooManyStates { limit: 10_000 });
    let mut lazy = GenerativeGame::with_options(&endless, options).unwrap();
    let b = Belief::new(vec![0.5, 0.5]).unwrap();
    let s: Search = planner(pedagogic(2.0), Rollout::Uniform, 0, 500)
        .search(&mut lazy, 0, StateId::new(0), &b, Run::default())
        .unwrap();
    assert_eq!(s.simulations, 500);
    // γ^d < 10^-3 first at d = 66: states 0..=66 are discovered, 0..=65 expanded.
    assert_eq!((lazy.num_states(), lazy.num_expanded()), (67, 66));
    assert_eq!(lazy.state(StateId::new(66)).unwrap(), &66);
    let p = planner(pedagogic(2.0), Rollout::None, 0, 500).with_max_depth(5).unwrap();
    let mut lazy = GenerativeGame::with_options(&endless, options).unwrap();
    p.search(&mut lazy, 0, StateId::new(0), &b, Run::default()).unwrap();
    assert!(lazy.num_expanded() <= 5, "{}", lazy.num_expanded());
}

/// The endless walk, with one kind of broken table at state 2 only: a search must reach
/// it before the game says anything wrong.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Fault {
    Sum,
    NanReward,
    NoHumanActions,
    DuplicateRobotAction,
    EmptySupport,
}

#[derive(Debug)]
struct Broken(Fault);

impl CirlGame for Broken {
    type State = u32;
    type HumanAction = usize;
    type RobotAction = usize;
    type Objective = usize;
    type Reward = f64;
    fn initial_state(&self) -> u32 {
        0
    }
    fn objectives(&self) -> Vec<usize> {
        vec![0, 1]
    }
    fn prior(&self) -> Vec<f64> {
        vec![0.5, 0.5]
    }
    fn human_actions(&self, s: &u32) -> Vec<usize> {
        if *s == 2 && self.0 == Fault::NoHumanActions { vec![] } else { vec![0, 1] }
    }
    fn robot_actions(&self, s: &u32) -> Vec<usize> {
        if *s == 2 && self.0 == Fault::DuplicateRobotAction { vec![0, 0] } else { vec![0, 1] }
    }
    fn transition(&self, s: &u32, _: &usize, _: &usize) -> Vec<(u32, f64)> {
        match (*s, self.0) {
            (2, Fault::Sum) => vec![(3, 0.9)],
            (2, Fault::EmptySupport) => vec![],
            _ => vec![(s + 1, 1.0)],
        }
    }
    fn reward(&self, s: &u32, h: &usize, r: &usize, theta: &usize) -> f64 {
        if *s == 2 && self.0 == Fault::NanReward { f64::NAN } else { f64::from(u8::from(h == theta && r == theta)) }
    }
    fn discount(&self) -> f64 {
        1.0
    }
    fn horizon(&self) -> Option<usize> {
        Some(6)
    }
}

#[test]
fn bad_input_is_a_typed_error() {
    let b = Belief::new(vec![0.5, 0.5]).unwrap();
    let ok = planner(pedagogic(2.0), Rollout::Uniform, 0, 200);

    // Broken tables, met when the search first stands on state 2 (the compile meets them
    // too, with the same error); states 0 and 1 are fine.
    for fault in [Fault::Sum, Fault::NanReward, Fault::NoHumanActions, Fault::DuplicateRobotAction, Fault::EmptySupport]
    {
        let game = Broken(fault);
        let compiled = CompiledGame::new(&game).err().unwrap();
        let mut lazy = GenerativeGame::new(&game).unwrap();
        // By hand: state 0's and 1's pairs read fine, and lead to 1 and 2.
        let pair = ActionPair::new(RobotActionId::new(1), HumanActionId::new(0));
        for s in [0, 1] {
            let next = read(&mut lazy, StateId::new(s), pair).unwrap().0;
            assert_eq!(lazy.state(next[0]).unwrap(), &(s as u32 + 1));
        }
        // State 2's actions, or its pair, break.
        let by_hand = read(&mut lazy, StateId::new(2), pair).unwrap_err();
        let e = ok.search(&mut lazy, 0, StateId::new(0), &b, Run::default()).unwrap_err();
        assert_eq!(std::mem::discriminant(&e), std::mem::discriminant(&by_hand), "{e} / {by_hand}");
        // The same kind of error (the compile meets state 2's pairs in another order).
        assert_eq!(std::mem::discriminant(&e), std::mem::discriminant(&compiled), "{e} / {compiled}");
        match fault {
            Fault::Sum => assert!(matches!(e, Error::NotADistribution { .. }), "{e}"),
            Fault::NanReward => assert!(matches!(e, Error::NonFiniteReward { .. }), "{e}"),
            Fault::NoHumanActions => assert!(matches!(e, Error::EmptySet { what: "human actions", .. }), "{e}"),
            Fault::DuplicateRobotAction => assert!(matches!(e, Error::DuplicateLabel { .. }), "{e}"),
            Fault::EmptySupport => assert!(matches!(e, Error::EmptySet { .. }), "{e}"),
        }
        // A search that never reaches state 2 succeeds.
        let short = planner(pedagogic(2.0), Rollout::None, 0, 200);
        let mut lazy = GenerativeGame::new(&game).unwrap();
        assert!(short.search(&mut lazy, 5, StateId::new(0), &b, Run::default()).is_ok(), "{fault:?}");
    }

    // The game's own settings, at construction.
    let bad = |toy: Toy| GenerativeGame::new(&toy).unwrap_err();
    assert!(matches!(bad(Toy { prior: vec![0.5, 0.4], ..Toy::default() }), Error::NotADistribution { .. }));
    assert!(matches!(bad(Toy { prior: vec![1.0], ..Toy::default() }), Error::LengthMismatch { .. }));
    assert!(matches!(bad(Toy { prior: vec![f64::NAN, 1.0], ..Toy::default() }), Error::InvalidProbability { .. }));
    assert!(matches!(bad(Toy { duplicate_objective: true, ..Toy::default() }), Error::DuplicateLabel { .. }));
    assert!(matches!(bad(Toy { objectives: 0, prior: vec![], ..Toy::default() }), Error::EmptySet { .. }));
    assert!(matches!(bad(Toy { discount: 1.5, ..Toy::default() }), Error::InvalidParameter { .. }));
    assert!(matches!(bad(Toy { discount: f64::NAN, ..Toy::default() }), Error::InvalidParameter { .. }));
    assert!(matches!(bad(Toy { horizon: None, ..Toy::default() }), Error::MissingHorizon { .. }));
    assert!(matches!(bad(Toy { horizon: Some(0), ..Toy::default() }), Error::InvalidParameter { .. }));

    let toy = Toy::default();
    let mut lazy = GenerativeGame::new(&toy).unwrap();
    // A literal model POMCP does not simulate, refused as by the compiled search.
    let team = HumanModel::new(HumanKind::Pedagogic, common::rule(2.0))
        .with_literal_model(cirl::human::LiteralModel::team_optimal(0.95).unwrap())
        .unwrap();
    let team = planner(team, Rollout::Uniform, 0, 10);
    let compiled = CompiledGame::new(&toy).unwrap();
    let t = compiled.tables();
    assert!(matches!(team.search(&**t, 0, t.initial_state(), &b, Run::default()), Err(Error::Unsupported { .. })));
    let s0 = StateId::new(0);
    assert!(matches!(team.search(&mut lazy, 0, s0, &b, Run::default()), Err(Error::Unsupported { .. })));
    // Planners that need compiled tables search the subgame below the root, compiled from
    // the user's game: the compiled search, and the cache reads nothing.
    for p in [
        Pomcp::new(pedagogic(2.0)),
        planner(human(HumanKind::Literal, 2.0), Rollout::Uniform, 0, 10),
        planner(pedagogic(2.0), Rollout::Literal, 0, 10),
        planner(pedagogic(2.0), Rollout::Uniform, 0, 10).with_literal_prior(1.0).unwrap(),
        planner(
            pedagogic(2.0),
            Rollout::custom(|_, _, _, _, _| ActionPair::new(RobotActionId::new(0), HumanActionId::new(0))),
            0,
            10,
        ),
    ] {
        let full = p.search(&**t, 0, t.initial_state(), &b, Run::default()).unwrap();
        assert_eq!(search_bits(&full), search_bits(&p.search(&mut lazy, 0, s0, &b, Run::default()).unwrap()));
    }
    assert_eq!(lazy.num_expanded(), 0);
    // A prepared table belongs to compiled tables.
    let prepared = Pomcp::new(pedagogic(2.0));
    let prepared = prepared.clone().with_literal_table(prepared.prepare(t).unwrap().unwrap());
    let e = prepared.search(&mut lazy, 0, s0, &b, Run::default()).unwrap_err();
    assert!(matches!(e, Error::Unsupported { .. }), "{e}");
    // Without a horizon there is no subgame.
    let mut endless_lazy = GenerativeGame::new(Toy { horizon: None, discount: 0.9, ..Toy::default() }).unwrap();
    let e = Pomcp::new(pedagogic(2.0)).search(&mut endless_lazy, 0, s0, &b, Run::default()).unwrap_err();
    assert!(matches!(e, Error::MissingHorizon { .. }), "{e}");
    // The root: terminal, at the horizon, a wrong belief.
    for (t, s) in [(0, 3), (3, 0), (7, 1)] {
        let s = lazy.discover(&s).unwrap();
        let e = ok.search(&mut lazy, t, s, &b, Run::default()).unwrap_err();
        assert!(matches!(e, Error::OutsideStateSpace { .. }), "{e}");
    }
    for (belief, check) in
        [(vec![1.0], "len"), (vec![0.5, 0.6], "sum"), (vec![f64::NAN, 1.0], "nan"), (vec![-0.5, 1.5], "negative")]
    {
        // A short belief reaches the search; one that is not a distribution cannot be made.
        let e = match Belief::new(belief) {
            Ok(short) => ok.search(&mut lazy, 0, s0, &short, Run::default()).unwrap_err(),
            Err(e) => e,
        };
        let right = match check {
            "len" => matches!(e, Error::LengthMismatch { .. }),
            "sum" => matches!(e, Error::NotADistribution { .. }),
            _ => matches!(e, Error::InvalidProbability { .. }),
        };
        assert!(right, "{check}: {e}");
    }
    // Ids out of range, and what is asked before it is read.
    assert!(matches!(lazy.state(StateId::new(99)), Err(Error::IdOutOfRange { what: "state", .. })));
    assert!(matches!(lazy.expand(StateId::new(99)), Err(Error::IdOutOfRange { .. })));
    assert!(matches!(lazy.is_expanded(StateId::new(99)), Err(Error::IdOutOfRange { .. })));
    assert!(matches!(lazy.robot_action(s0, RobotActionId::new(0)), Err(Error::IdOutOfRange { len: 0, .. })));
    assert_eq!(lazy.num_actions(s0).unwrap_err(), Error::NotRead { what: "actions", state: 0 });
    let pair = ActionPair::new(RobotActionId::new(1), HumanActionId::new(1));
    assert_eq!(lazy.read(s0, pair).unwrap_err(), Error::NotRead { what: "actions", state: 0 });
    assert_eq!(lazy.expand(s0).unwrap(), (2, 2));
    let theta = cirl::game::ObjectiveId::new(0);
    assert_eq!(lazy.reward(s0, pair, theta).unwrap_err(), Error::NotRead { what: "reward and transition", state: 0 });
    assert!(matches!(lazy.transition(s0, pair), Err(Error::NotRead { .. })));
    assert_eq!(lazy.robot_action(s0, RobotActionId::new(1)).unwrap(), &1);
    assert!(matches!(lazy.human_action(s0, HumanActionId::new(2)), Err(Error::IdOutOfRange { len: 2, .. })));
    assert!(matches!(lazy.objective(cirl::game::ObjectiveId::new(2)), Err(Error::IdOutOfRange { .. })));

    // Budgets: the state limit, the cache's memory, the search's work.
    let endless = Toy { endless: true, horizon: None, discount: 0.9, ..Toy::default() };
    let options = CompileOptions::default().with_max_states(5);
    let mut lazy = GenerativeGame::with_options(&endless, options).unwrap();
    assert_eq!(ok.search(&mut lazy, 0, s0, &b, Run::default()).unwrap_err(), Error::TooManyStates { limit: 5 });
    let small = CompileOptions::default().with_limits(Limits::default().with_memory(3000).unwrap());
    let mut lazy = GenerativeGame::with_options(&endless, small).unwrap();
    let e = ok.search(&mut lazy, 0, s0, &b, Run::default()).unwrap_err();
    assert!(matches!(e, Error::BudgetExceeded { what: "bytes of the compiled tables", .. }), "{e}");
    let little = CompileOptions::default().with_limits(Limits::default().with_work(100).unwrap());
    let mut lazy = GenerativeGame::with_options(&toy, little).unwrap();
    let e = ok.search(&mut lazy, 0, s0, &b, Run::default()).unwrap_err();
    assert!(matches!(e, Error::BudgetExceeded { .. }), "{e}");
}

#[test]
fn every_pair_read_on_demand_is_the_compiled_pair() {
    // Read by hand, in an order no search would use (last state first), every pair of
    // two games gives the compiled rewards and transitions, successors matched by label.
    let toy = Toy { horizon: Some(4), ..Toy::default() };
    let seed = ChefWorld::paper().with_horizon(3).unwrap();
    fn check<G: CirlGame>(game: &G) {
        let whole = CompiledGame::new(game).unwrap();
        let t = whole.tables();
        let mut lazy = GenerativeGame::new(game).unwrap();
        let mut pairs = 0;
        for s in (0..t.num_states()).rev().map(StateId::new) {
            let id = lazy.discover(whole.state(s).unwrap()).unwrap();
            assert_eq!(lazy.is_terminal(id).unwrap(), t.is_terminal(s).unwrap());
            lazy.expand(id).unwrap();
            for r in 0..t.num_robot_actions(s).unwrap() {
                for h in 0..t.num_human_actions(s).unwrap() {
                    let pair = ActionPair::new(RobotActionId::new(r), HumanActionId::new(h));
                    lazy.read(id, pair).unwrap();
                    for th in t.objectives() {
                        assert_eq!(
                            lazy.reward(id, pair, th).unwrap().to_bits(),
                            t.reward(s, pair, th).unwrap().to_bits()
                        );
                    }
                    let (next, p) = t.transition(s, pair).unwrap();
                    let (lnext, lp) = lazy.transition(id, pair).unwrap().unwrap();
                    let lnext: Vec<StateId> = lnext.to_vec();
                    assert_eq!(
                        p.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
                        lp.iter().map(|x| x.to_bits()).collect::<Vec<_>>()
                    );
                    for (a, b) in next.iter().zip(&lnext) {
                        assert_eq!(whole.state(*a).unwrap(), lazy.state(*b).unwrap());
                    }
                    pairs += 1;
                }
            }
            assert_eq!(lazy.robot_actions(id).unwrap(), whole.robot_actions(s).unwrap());
            assert_eq!(lazy.human_actions(id).unwrap(), whole.human_actions(s).unwrap());
        }
        assert_eq!((lazy.num_states(), lazy.num_pairs_read()), (t.num_states(), pairs));
        // Out of range: a terminal state has no pair, an objective past |Θ|.
        let pair = ActionPair::new(RobotActionId::new(0), HumanActionId::new(0));
        if let Some(end) = t.states().find(|&s| t.is_terminal(s).unwrap()) {
            let end = lazy.state_id(whole.state(end).unwrap()).unwrap();
            assert!(matches!(lazy.read(end, pair), Err(Error::IdOutOfRange { what: "robot action", .. })));
        }
        let s0 = lazy.state_id(whole.state(t.initial_state()).unwrap()).unwrap();
        let nt = t.num_objectives();
        assert!(matches!(lazy.reward(s0, pair, cirl::game::ObjectiveId::new(nt)), Err(Error::IdOutOfRange { .. })));
        let wide = ActionPair::new(RobotActionId::new(0), HumanActionId::new(99));
        assert!(matches!(lazy.read(s0, wide), Err(Error::IdOutOfRange { what: "human action", .. })));
        assert!(matches!(lazy.read(StateId::new(999), pair), Err(Error::IdOutOfRange { what: "state", .. })));
    }
    check(&toy);
    check(&seed);
}

/// One closed loop of a replanning POMCP robot against the human `f` on `game`, seeded
/// `seed`, shown in full (the two games' episodes have different types).
fn play<G, M, F>(planner: &Pomcp, seed: u64, f: F, theta: &Vec<u8>, game: M) -> String
where
    G: CirlGame<
            State = cirl::domains::CountState,
            HumanAction = cirl::domains::CountAction,
            RobotAction = cirl::domains::CountAction,
            Objective = Vec<u8>,
        > + std::fmt::Debug,
    M: cirl::game::TypedModel<G>,
    F: FnMut(
        usize,
        &cirl::domains::CountState,
        &cirl::domains::CountAction,
        &Vec<u8>,
        &[cirl::domains::CountAction],
    ) -> Vec<f64>,
{
    let mut robot = cirl::solver::PomcpRobot::new(planner.clone(), seed);
    let mut human = cirl::eval::humans::FromFn::new(f);
    let ep = cirl::eval::closed_loop(game, &mut robot, &mut human, theta, None, &mut cirl::eval::seeded(seed)).unwrap();
    assert_eq!(ep.steps.len(), 3);
    format!("{ep:?}")
}

#[test]
fn a_generative_closed_loop_is_the_compiled_closed_loop() {
    use cirl::domains::{CountAction, CountState};
    use cirl::eval::humans::FromFn;
    use cirl::eval::{closed_loop, seeded};
    use cirl::solver::PomcpRobot;
    // The authors' recipes with up to 6 of each ingredient (16,808 states), three turns.
    let recipes = vec![vec![0, 0, 2, 2, 0], vec![0, 2, 0, 2, 0]];
    let w = CountChefWorld::new(5, 6, recipes.clone(), 2).unwrap().with_discount(0.95, Some(3)).unwrap();
    let toy = Toy { horizon: None, discount: 0.8, ..Toy::default() };
    let whole = CompiledGame::new(&w).unwrap();
    // Two humans: uniform, and one who adds the first ingredient her recipe still lacks.
    let uniform =
        |_: usize, _: &CountState, _: &CountAction, _: &Vec<u8>, a: &[CountAction]| vec![1.0 / a.len() as f64; a.len()];
    let teacher = |_: usize, s: &CountState, _: &CountAction, theta: &Vec<u8>, a: &[CountAction]| {
        let CountState::Counts(n) = s else { return vec![1.0 / a.len() as f64; a.len()] };
        let wanted = (0..n.len()).find(|&i| n[i] < theta[i]);
        let i = a.iter().position(|x| matches!((x, wanted), (CountAction::Add(i), Some(w)) if *i == w)).unwrap_or(0);
        let mut p = vec![0.1 / (a.len() - 1) as f64; a.len()];
        p[i] = 0.9;
        p
    };
    let mut lazy = GenerativeGame::new(&w).unwrap();
    for (k, seed) in [0u64, 5, 11].into_iter().enumerate() {
        let p = planner(pedagogic(5.0), Rollout::Uniform, 0, 1000);
        for (j, theta) in recipes.iter().enumerate() {
            // The same human on the compiled game and on the generative one.
            let (a, b) = if (k + j) % 2 == 0 {
                (play(&p, seed, uniform, theta, &whole), play(&p, seed, uniform, theta, &mut lazy))
            } else {
                (play(&p, seed, teacher, theta, &whole), play(&p, seed, teacher, theta, &mut lazy))
            };
            assert_eq!(a, b, "seed {seed}, recipe {theta:?}");
        }
    }
    assert!(lazy.num_states() < whole.tables().num_states());
    // With a horizon, `max_turns` does not shorten the episode.
    let p = planner(pedagogic(5.0), Rollout::Uniform, 0, 300);
    let a = closed_loop(
        &whole,
        &mut PomcpRobot::new(p.clone(), 2),
        &mut FromFn::new(uniform),
        &recipes[0],
        Some(1),
        &mut seeded(2),
    )
    .unwrap();
    let b = closed_loop(
        &mut lazy,
        &mut PomcpRobot::new(p.clone(), 2),
        &mut FromFn::new(uniform),
        &recipes[0],
        Some(1),
        &mut seeded(2),
    )
    .unwrap();
    assert_eq!(format!("{a:?}"), format!("{b:?}"));
    assert_eq!(b.steps.len(), 3);
    // A game without a horizon: `max_turns` ends the episode; without it, an error.
    let whole = CompiledGame::new(&toy).unwrap();
    let mut lazy = GenerativeGame::new(&toy).unwrap();
    let p = planner(pedagogic(2.0), Rollout::Uniform, 0, 300);
    let half = |_: usize, _: &u32, _: &usize, _: &usize, a: &[usize]| vec![1.0 / a.len() as f64; a.len()];
    let mut robot = PomcpRobot::new(p.clone(), 1);
    let a = closed_loop(&whole, &mut robot, &mut FromFn::new(half), &1, Some(4), &mut seeded(1)).unwrap();
    let b = closed_loop(&mut lazy, &mut robot, &mut FromFn::new(half), &1, Some(4), &mut seeded(1)).unwrap();
    assert_eq!(format!("{a:?}"), format!("{b:?}"));
    let e = closed_loop(&mut lazy, &mut robot, &mut FromFn::new(half), &1, None, &mut seeded(1));
    assert!(matches!(e, Err(Error::MissingHorizon { .. })));
    // Bad objectives and human policies.
    let e = closed_loop(&mut lazy, &mut robot, &mut FromFn::new(half), &7, Some(2), &mut seeded(1));
    assert!(matches!(e, Err(Error::Unknown { what: "objective", .. })));
    let short = |_: usize, _: &u32, _: &usize, _: &usize, _: &[usize]| vec![1.0];
    let e = closed_loop(&mut lazy, &mut robot, &mut FromFn::new(short), &1, Some(2), &mut seeded(1));
    assert!(matches!(e, Err(Error::LengthMismatch { .. })));
    let heavy = |_: usize, _: &u32, _: &usize, _: &usize, _: &[usize]| vec![0.7, 0.7];
    let e = closed_loop(&mut lazy, &mut robot, &mut FromFn::new(heavy), &1, Some(2), &mut seeded(1));
    assert!(matches!(e, Err(Error::NotADistribution { .. })));
    let nan = |_: usize, _: &u32, _: &usize, _: &usize, _: &[usize]| vec![f64::NAN, 1.0];
    let e = closed_loop(&mut lazy, &mut robot, &mut FromFn::new(nan), &1, Some(2), &mut seeded(1));
    assert!(matches!(e, Err(Error::InvalidProbability { .. })));
}

/// A game that only samples its transitions: `inner`'s, drawn as the crate draws from a
/// listed distribution (successors merged in order of first appearance, zeros dropped,
/// one uniform draw), so that its searches and episodes can be compared bit for bit.
#[derive(Debug)]
struct Sampled<G>(G);

impl<G: CirlGame> CirlGame for Sampled<G> {
    type State = G::State;
    type HumanAction = G::HumanAction;
    type RobotAction = G::RobotAction;
    type Objective = G::Objective;
    type Reward = G::Reward;
    fn initial_state(&self) -> G::State {
        self.0.initial_state()
    }
    fn objectives(&self) -> Vec<G::Objective> {
        self.0.objectives()
    }
    fn prior(&self) -> Vec<f64> {
        self.0.prior()
    }
    fn human_actions(&self, s: &G::State) -> Vec<G::HumanAction> {
        self.0.human_actions(s)
    }
    fn robot_actions(&self, s: &G::State) -> Vec<G::RobotAction> {
        self.0.robot_actions(s)
    }
    fn sample_transition(
        &self,
        s: &G::State,
        h: &G::HumanAction,
        r: &G::RobotAction,
        rng: &mut dyn cirl::rand::Rng,
    ) -> Option<G::State> {
        use cirl::rand::RngExt;
        let mut merged: Vec<(G::State, f64)> = Vec::new();
        for (x, p) in self.0.transition(s, h, r) {
            match merged.iter_mut().find(|(y, _)| *y == x) {
                Some(m) => m.1 += p,
                None if p > 0.0 => merged.push((x, p)),
                None => {}
            }
        }
        let u: f64 = rng.random();
        let total: f64 = merged.iter().map(|m| m.1).sum();
        let mut acc = 0.0;
        let last = merged.last()?.0.clone();
        merged
            .into_iter()
            .find(|(_, p)| {
                acc += p;
                u * total < acc
            })
            .map(|m| m.0)
            .or(Some(last))
    }
    fn reward(&self, s: &G::State, h: &G::HumanAction, r: &G::RobotAction, theta: &G::Objective) -> G::Reward {
        self.0.reward(s, h, r, theta)
    }
    fn is_terminal(&self, s: &G::State) -> bool {
        self.0.is_terminal(s)
    }
    fn discount(&self) -> f64 {
        self.0.discount()
    }
    fn horizon(&self) -> Option<usize> {
        self.0.horizon()
    }
}

#[test]
fn a_game_that_only_samples_can_be_searched_and_played_but_not_compiled() {
    use cirl::eval::humans::Uniform;
    use cirl::eval::{closed_loop, seeded};
    use cirl::solver::PomcpRobot;
    let toy = Toy { horizon: Some(4), ..Toy::default() };
    let sampled = Sampled(toy.clone());
    assert!(matches!(CompiledGame::new(&sampled), Err(Error::EmptySet { what: "transition", .. })));
    let whole = CompiledGame::new(&toy).unwrap();
    let t = whole.tables();
    let b = Belief::new(vec![0.2, 0.8]).unwrap();
    for p in searches() {
        let mut lazy = GenerativeGame::new(&sampled).unwrap();
        let s0 = lazy.initial_state();
        let part = p.search(&mut lazy, 0, s0, &b, Run::default()).unwrap();
        let full = p.search(&**t, 0, t.initial_state(), &b, Run::default()).unwrap();
        assert_eq!(search_bits(&full), search_bits(&part));
        // The sampled pairs list no transition.
        let pair = ActionPair::new(RobotActionId::new(0), HumanActionId::new(0));
        lazy.read(s0, pair).unwrap();
        assert_eq!(lazy.transition(s0, pair).unwrap(), None);
    }
    // A closed loop: the episode of the listed game, without its probability.
    let p = planner(pedagogic(2.0), Rollout::Uniform, 0, 300);
    let mut lazy = GenerativeGame::new(&sampled).unwrap();
    let a = closed_loop(&whole, &mut PomcpRobot::new(p.clone(), 3), &mut Uniform, &1, None, &mut seeded(4)).unwrap();
    let b = closed_loop(&mut lazy, &mut PomcpRobot::new(p, 3), &mut Uniform, &1, None, &mut seeded(4)).unwrap();
    assert!(a.probability.is_some_and(|p| p > 0.0) && b.probability.is_none());
    assert_eq!(format!("{:?}", a.steps), format!("{:?}", b.steps));
    assert_eq!(a.discounted_return.to_bits(), b.discounted_return.to_bits());
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig { cases: 200, ..proptest::prelude::ProptestConfig::default() })]
    /// On random games (stochastic transitions with repeated successors, terminal states,
    /// state-dependent action sets, priors with zeros, γ = 1 or below), the generative
    /// search from the root, with each human rule and both rollouts, is the compiled one.
    #[test]
    fn on_random_games_the_generative_search_is_the_compiled_search(
        game in cirl::testing::random_game(&cirl::testing::RandomGameConfig::default().with_horizon(4).with_objectives(3).with_discounting(true)),
        beta in proptest::prop_oneof![proptest::prelude::Just(f64::INFINITY), 0.5f64..8.0],
        uniform in proptest::bool::ANY,
        seed in 0u64..1000,
    ) {
        let whole = CompiledGame::new(&game).unwrap();
        let t = whole.tables();
        let rollout = if uniform { Rollout::Uniform } else { Rollout::None };
        let p = planner(pedagogic(beta), rollout, seed, 300);
        let mut lazy = GenerativeGame::new(&game).unwrap();
        same_search(&p, &whole, &mut lazy, 0, t.initial_state(), t.prior());
        proptest::prop_assert!(lazy.num_expanded() <= t.num_states());
    }
}
