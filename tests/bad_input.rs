//! Every bad input of the game model gets a typed error, never a panic or NaN.

mod common;

use cirl::belief::Belief;
use cirl::domains::CountChefWorld;
use cirl::game::{ActionPair, CompileOptions, CompiledGame, HumanActionId, RobotActionId, StateId};
use cirl::human::{Boltzmann, EpsilonGreedy, HumanModel, LiteralHuman, LiteralModel, Rational, RuleSpec};
use cirl::pedagogic::{FixedPointOptions, Selection};
use cirl::pomdp::{Names, Pomdp};
use cirl::prelude::Solver;
use cirl::solver::Run;
use cirl::solver::{CoordinatorSolver, ExactSolver, PlanSolver, PointBasedSolver, SweepOptions};
use cirl::{Error, robot};
use common::{Toy, pedagogic};

fn compile(t: Toy) -> Result<CompiledGame<Toy>, Error> {
    CompiledGame::new(&t)
}

#[test]
fn the_toy_game_is_valid() {
    let g = compile(Toy::default()).unwrap();
    assert_eq!(g.tables().num_states(), 4);
    let a = ActionPair::new(RobotActionId::new(0), HumanActionId::new(0));
    let (next, p) = g.tables().transition(StateId::new(2), a).unwrap();
    assert_eq!(next, &[StateId::new(0), StateId::new(1)], "repeated successors are summed");
    assert_eq!(p, &[0.5, 0.5]);
}

#[test]
fn empty_sets() {
    let e = compile(Toy { objectives: 0, prior: vec![], ..Toy::default() }).unwrap_err();
    assert_eq!(e, Error::EmptySet { what: "objectives", context: None });
    let e = compile(Toy { human_actions: 0, ..Toy::default() }).unwrap_err();
    assert!(matches!(e, Error::EmptySet { what: "human actions", .. }), "{e}");
    let e = compile(Toy { robot_actions: 0, ..Toy::default() }).unwrap_err();
    assert!(matches!(e, Error::EmptySet { what: "robot actions", .. }), "{e}");
    let e = compile(Toy { empty_support: true, ..Toy::default() }).unwrap_err();
    assert!(matches!(e, Error::EmptySet { what: "transition", .. }), "{e}");
}

#[test]
fn transitions_that_are_not_distributions() {
    let e = compile(Toy { probs: vec![0.7, 0.2], ..Toy::default() }).unwrap_err();
    assert!(matches!(e, Error::NotADistribution { what: "transition", sum, .. } if (sum - 0.9).abs() < 1e-12), "{e}");
    let e = compile(Toy { probs: vec![1.2, -0.2], ..Toy::default() }).unwrap_err();
    assert!(matches!(e, Error::InvalidProbability { what: "transition", index: 1, .. }), "{e}");
    let e = compile(Toy { probs: vec![f64::NAN, 1.0], ..Toy::default() }).unwrap_err();
    assert!(matches!(e, Error::InvalidProbability { what: "transition", index: 0, .. }), "{e}");
    let e = compile(Toy { probs: vec![f64::INFINITY, 0.0], ..Toy::default() }).unwrap_err();
    assert!(matches!(e, Error::InvalidProbability { .. }), "{e}");
    // Within the stated tolerance (1e-9) is accepted.
    assert!(compile(Toy { probs: vec![0.7 + 5e-10, 0.3], ..Toy::default() }).is_ok());
    assert!(compile(Toy { probs: vec![0.7 + 5e-9, 0.3], ..Toy::default() }).is_err());
}

#[test]
fn non_finite_rewards() {
    for v in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let e = compile(Toy { reward_override: Some(v), ..Toy::default() }).unwrap_err();
        assert!(matches!(e, Error::NonFiniteReward { ref state, .. } if state == "0"), "{e}");
    }
}

#[test]
fn discount_out_of_range() {
    for g in [-0.1, 1.0 + 1e-12, f64::NAN, f64::INFINITY] {
        let e = compile(Toy { discount: g, ..Toy::default() }).unwrap_err();
        assert!(matches!(e, Error::InvalidParameter { name: "discount", .. }), "{e}");
    }
    assert!(compile(Toy { discount: 0.0, ..Toy::default() }).is_ok());
}

#[test]
fn horizon_rules() {
    let e = compile(Toy { horizon: None, ..Toy::default() }).unwrap_err();
    assert_eq!(e, Error::MissingHorizon { discount: 1.0 });
    let e = compile(Toy { horizon: Some(0), ..Toy::default() }).unwrap_err();
    assert!(matches!(e, Error::InvalidParameter { name: "horizon", .. }));
    // γ < 1 without a horizon is a valid game, but the exact solver needs a horizon.
    let g = compile(Toy { horizon: None, discount: 0.9, ..Toy::default() }).unwrap();
    let e = ExactSolver::new(pedagogic(f64::INFINITY)).solve(&g, Run::default()).unwrap_err();
    assert!(matches!(e, Error::MissingHorizon { .. }));
    // The literal human of such a game is the stationary one.
    assert_eq!(LiteralHuman::new(g.tables(), &Rational).unwrap().horizon(), None);
    // The finite-horizon plan solvers need a horizon too.
    let e = PlanSolver::new(pedagogic(f64::INFINITY)).solve(&g, Run::default()).unwrap_err();
    assert!(matches!(e, Error::MissingHorizon { .. }));
    let e = CoordinatorSolver::new(pedagogic(f64::INFINITY)).unwrap().solve(&g, Run::default()).unwrap_err();
    assert!(matches!(e, Error::MissingHorizon { .. }));
    assert!(matches!(g.with_horizon(Some(0)), Err(Error::InvalidParameter { .. })));
    let g1 = compile(Toy::default()).unwrap();
    assert!(matches!(g1.with_horizon(None), Err(Error::MissingHorizon { .. })));
}

#[test]
fn beta_and_rule_parameters_out_of_range() {
    for b in [0.0, -2.0, f64::NAN, f64::NEG_INFINITY, f64::INFINITY] {
        let e = Boltzmann::new(b).unwrap_err();
        assert!(matches!(e, Error::InvalidParameter { name: "beta", .. }), "{e}");
    }
    assert!(Boltzmann::new(1e-300).is_ok());
    for e in [-1e-9, 1.0 + 1e-9, f64::NAN] {
        assert!(matches!(EpsilonGreedy::new(e), Err(Error::InvalidParameter { name: "epsilon", .. })));
    }
    // A β that overflows to ∞ in a front end's text is an error, not the rational human.
    assert!(matches!("1e400".parse::<RuleSpec>(), Err(Error::InvalidParameter { name: "beta", .. })));
    // Fixed-point and sweep options are checked when set.
    let o = FixedPointOptions::default();
    for t in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        assert!(matches!(o.with_tolerance(t), Err(Error::InvalidParameter { name: "tolerance", .. })));
    }
    assert!(matches!(o.with_max_iterations(0), Err(Error::InvalidParameter { name: "max_iterations", .. })));
    for d in [0.0, -0.5, 1.5, f64::NAN] {
        assert!(matches!(o.with_damping(d), Err(Error::InvalidParameter { name: "damping", .. })));
    }
    assert!(matches!(SweepOptions::default().with_max_sweeps(0), Err(Error::InvalidParameter { .. })));
    // The authors' IRL baseline needs 0 ≤ γ_H < 1, whichever way it is built.
    for d in [1.0, 1.5, -0.1, f64::NAN, f64::INFINITY] {
        for e in [
            HumanModel::irl_baseline(Rational, d).unwrap_err(),
            HumanModel::literal(Rational).with_literal_model(LiteralModel::TeamOptimal { discount: d }).unwrap_err(),
            LiteralModel::team_optimal(d).unwrap_err(),
        ] {
            assert!(matches!(e, Error::InvalidParameter { name: "literal discount", .. }), "{e}");
        }
    }
    // POMCP does not simulate it (its rollout reads the literal table as the game's value).
    let g = compile(Toy::default()).unwrap();
    let t = g.tables();
    let p = cirl::solver::Pomcp::new(HumanModel::irl_baseline(Rational, 0.95).unwrap());
    for e in [p.prepare(t).unwrap_err(), p.search(&**t, 0, t.initial_state(), t.prior(), Run::default()).unwrap_err()] {
        assert!(matches!(e, Error::Unsupported { .. }), "{e}");
    }
    // Nor does it take a team-optimal table prepared elsewhere.
    let time_indexed = cirl::solver::Pomcp::new(HumanModel::literal(Rational));
    let table = LiteralHuman::team_optimal(t, &Rational, 0.95).unwrap();
    let shared = time_indexed.with_literal_table(table);
    let e = shared.search(&**t, 0, t.initial_state(), t.prior(), Run::default()).unwrap_err();
    assert!(matches!(e, Error::Unsupported { .. }), "{e}");
    // A selection for the literal human, who has no fixed point.
    assert!(matches!(
        ExactSolver::new(HumanModel::literal(Rational)).with_selection(Selection::LiteralStart),
        Err(Error::Unsupported { .. })
    ));
}

#[test]
fn priors_that_are_not_distributions() {
    let e = compile(Toy { prior: vec![0.5, 0.6], ..Toy::default() }).unwrap_err();
    assert!(matches!(e, Error::NotADistribution { what: "prior", .. }), "{e}");
    let e = compile(Toy { prior: vec![1.5, -0.5], ..Toy::default() }).unwrap_err();
    assert!(matches!(e, Error::InvalidProbability { what: "prior", index: 1, .. }), "{e}");
    let e = compile(Toy { prior: vec![f64::NAN, 1.0], ..Toy::default() }).unwrap_err();
    assert!(matches!(e, Error::InvalidProbability { what: "prior", .. }), "{e}");
    let e = compile(Toy { prior: vec![1.0], ..Toy::default() }).unwrap_err();
    assert_eq!(e, Error::LengthMismatch { what: "prior", expected: 2, found: 1 });
    let g = compile(Toy::default()).unwrap();
    assert!(matches!(g.with_prior(vec![0.0, 0.0]), Err(Error::NotADistribution { .. })));
    assert!(CountChefWorld::table1().with_prior(vec![0.25; 3]).is_err());
}

#[test]
fn duplicates_and_endless_games() {
    let e = compile(Toy { duplicate_objective: true, ..Toy::default() }).unwrap_err();
    assert!(matches!(e, Error::DuplicateLabel { what: "objective", .. }), "{e}");
    let e = CompiledGame::with_options(
        &Toy { endless: true, ..Toy::default() },
        CompileOptions::default().with_max_states(50),
    )
    .unwrap_err();
    assert_eq!(e, Error::TooManyStates { limit: 50 });
}

#[test]
fn zero_evidence_and_component_inputs() {
    let b = Belief::new(vec![0.0, 1.0]).unwrap();
    assert_eq!(b.update(&[1.0, 0.0]), Err(Error::ZeroEvidence));
    // The off-path rule keeps the belief; a bad likelihood is still an error.
    assert_eq!(b.update_or_keep(&[1.0, 0.0]).unwrap(), b);
    assert!(matches!(b.update_or_keep(&[1.0]), Err(Error::LengthMismatch { .. })));
    assert!(matches!(b.update_or_keep(&[f64::NAN, 1.0]), Err(Error::InvalidProbability { .. })));
    assert!(matches!(robot::choose(&[]), Err(Error::EmptySet { .. })));
    assert!(matches!(robot::choose(&[f64::NAN]), Err(Error::NonFiniteValue { .. })));
}

#[test]
fn errors_display_their_fields() {
    let e = compile(Toy { probs: vec![0.7, 0.2], ..Toy::default() }).unwrap_err();
    let msg = e.to_string();
    assert!(
        msg.contains("transition") && msg.contains("0.89") && msg.contains("1e-9") && msg.contains("state 0"),
        "{msg}"
    );
}

#[test]
fn plan_solver_limits_and_unsupported_combinations() {
    let g = compile(Toy::default()).unwrap();
    // The coordinator's human is the pedagogic rational human by construction.
    for b in [0.5, 5.0] {
        let e = CoordinatorSolver::new(pedagogic(b)).unwrap_err();
        assert!(matches!(e, Error::Unsupported { .. }), "{e}");
    }
    let e = CoordinatorSolver::new(HumanModel::pedagogic(EpsilonGreedy::new(0.1).unwrap())).unwrap_err();
    assert!(matches!(e, Error::Unsupported { .. }), "{e}");
    let e = CoordinatorSolver::new(HumanModel::literal(Rational)).unwrap_err();
    assert!(matches!(e, Error::Unsupported { .. }), "{e}");
    // Budgets are errors with the count, not hangs.
    let e = PlanSolver::new(pedagogic(f64::INFINITY)).with_budget(3).solve(&g, Run::default()).unwrap_err();
    assert!(matches!(e, Error::BudgetExceeded { limit: 3, needed, .. } if needed > 3.0), "{e}");
    let e =
        CoordinatorSolver::new(pedagogic(f64::INFINITY)).unwrap().with_budget(3).solve(&g, Run::default()).unwrap_err();
    assert!(matches!(e, Error::BudgetExceeded { limit: 3, .. }), "{e}");
    // Point-based parameters.
    let pb = PointBasedSolver::new(pedagogic(f64::INFINITY));
    assert!(matches!(pb.clone().with_points(0), Err(Error::InvalidParameter { name: "points", .. })));
    assert!(matches!(pb.with_resolution(0), Err(Error::InvalidParameter { name: "resolution", .. })));
    for tol in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        assert!(matches!(
            SweepOptions::default().with_tolerance(tol),
            Err(Error::InvalidParameter { name: "tolerance", .. })
        ));
    }
}

#[test]
fn pomdp_models_are_validated() {
    let g = compile(Toy::default()).unwrap();
    let good = Pomdp::coordinator(g.tables(), &Names::indices(g.tables())).unwrap();
    assert!(good.validate().is_ok());
    let mut p = good.clone();
    p.discount = 1.5;
    assert!(matches!(p.validate(), Err(Error::InvalidParameter { name: "discount", .. })));
    let mut p = good.clone();
    p.transitions[0][0][0].1 = f64::NAN;
    assert!(matches!(p.validate(), Err(Error::InvalidProbability { .. })));
    let mut p = good.clone();
    p.observation[0][0][0].1 = 0.5;
    assert!(matches!(p.validate(), Err(Error::NotADistribution { .. })));
    let mut p = good.clone();
    p.reward[0][0] = f64::INFINITY;
    assert!(matches!(p.validate(), Err(Error::NonFiniteValue { .. })));
    let mut p = good.clone();
    p.start.pop();
    assert!(matches!(p.validate(), Err(Error::LengthMismatch { .. })));
    assert!(matches!(p.value(2, &cirl::limits::Limits::default()), Err(Error::LengthMismatch { .. })));
    let mut p = good;
    p.actions.clear();
    assert!(matches!(p.validate(), Err(Error::EmptySet { .. })));
}
