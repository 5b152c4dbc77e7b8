//! Fitting the literal human's β from logged play (`human::fit_beta`): the coverage of the
//! likelihood-ratio interval on simulated data, the rational limit, the laws of the fit,
//! determinism and every error.

use cirl::Error;
use cirl::belief::Belief;
use cirl::domains::{CountAction, CountChefWorld, CountState};
use cirl::eval::{SimRng, closed_loop, humans, seeded};
use cirl::game::{CirlGame, CompiledGame, HumanActionId, Model, RobotActionId, StateId, Views};
use cirl::human::{
    BetaFit, Boltzmann, CHI2_1_95, ChoiceRule, FitData, FitOptions, LiteralHuman, LoggedEpisode, LoggedStep, Rational,
    fit_beta,
};
use cirl::limits::Limits;
use cirl::rand::RngExt;
use cirl::robot::Robot;

type Game = CompiledGame<CountChefWorld>;

/// A robot that plays uniformly at random, so that the human answers every robot action.
struct RandomRobot {
    rng: SimRng,
    belief: Belief,
}

impl Robot for RandomRobot {
    fn reset(&mut self, game: &dyn Model) -> cirl::Result<()> {
        self.belief = game.prior().clone();
        Ok(())
    }
    fn act(&mut self, game: &mut dyn Model, _: usize, s: StateId) -> cirl::Result<RobotActionId> {
        let (nr, _) = game.num_actions(s)?;
        Ok(RobotActionId::new(self.rng.random_range(0..nr)))
    }
    fn observe(&mut self, _: &dyn Model, _: usize, _: StateId, _: HumanActionId, _: StateId) -> cirl::Result<()> {
        Ok(())
    }
    fn belief(&self) -> &Belief {
        &self.belief
    }
}

fn table1() -> Game {
    CompiledGame::new(&CountChefWorld::table1()).unwrap()
}

/// `episodes` closed-loop episodes of the literal human of `rule` against the random robot,
/// θ drawn uniformly from the objectives of positive prior (Table 1's prior is uniform, so
/// there θ is drawn from the prior), all from `seed`.
fn simulate<G: CirlGame>(
    game: &CompiledGame<G>,
    rule: &dyn ChoiceRule,
    episodes: usize,
    seed: u64,
) -> Vec<LoggedEpisode<G>> {
    let mut human = humans::Literal::new(LiteralHuman::new(game.tables(), rule).unwrap());
    let mut rng = seeded(seed);
    let mut robot = RandomRobot { rng: seeded(seed ^ 0x5eed), belief: game.tables().prior().clone() };
    let prior = game.tables().prior();
    let support: Vec<usize> = (0..prior.len()).filter(|&th| prior[th] > 0.0).collect();
    (0..episodes)
        .map(|_| {
            let theta = game.objectives()[support[rng.random_range(0..support.len())]].clone();
            let ep = closed_loop(game, &mut robot, &mut human, &theta, Some(4), &mut rng).unwrap();
            LoggedEpisode::from(&ep)
        })
        .collect()
}

fn hide(episodes: Vec<LoggedEpisode<CountChefWorld>>) -> Vec<LoggedEpisode<CountChefWorld>> {
    episodes.into_iter().map(LoggedEpisode::without_objective).collect()
}

/// The episodes of one data set of the coverage runs (400 human actions), unless
/// `CIRL_FIT_EPISODES` says otherwise (docs/fit.md gives the coverage at other sizes). At
/// β = 5 a smaller data set often holds no mistake at all, and β̂ = ∞.
const EPISODES: usize = 200;
/// Data sets per setting: the issue's 200.
const DATA_SETS: usize = 200;

/// The share of `DATA_SETS` simulated data sets at β whose interval contains β.
fn coverage(beta: f64, known: bool) -> f64 {
    let game = table1();
    let rule = Boltzmann::new(beta).unwrap();
    let (mut covered, mut infinite, mut evaluations) = (0, 0, 0);
    for i in 0..DATA_SETS {
        let n = std::env::var("CIRL_FIT_EPISODES").ok().and_then(|v| v.parse().ok()).unwrap_or(EPISODES);
        let data = simulate(&game, &rule, n, 1_000 * beta as u64 + i as u64);
        let data = if known { data } else { hide(data) };
        let fit = fit_beta(&game, &data, &FitOptions::default()).unwrap();
        covered += usize::from(fit.contains(beta));
        infinite += usize::from(fit.beta.is_infinite());
        evaluations += fit.evaluations;
    }
    let share = covered as f64 / DATA_SETS as f64;
    eprintln!(
        "β = {beta}, θ {}: {covered}/{DATA_SETS} intervals contain β ({share:.3}); {infinite} with β̂ = ∞; {:.1} evaluations a fit",
        if known { "known" } else { "unknown" },
        evaluations as f64 / DATA_SETS as f64
    );
    share
}

// The issue's requirement: over 200 simulated data sets the interval covers the true β
// between 90 % and 99 % of the time (the nominal level is 95 %).
fn assert_coverage(share: f64) {
    assert!((0.90..=0.99).contains(&share), "coverage {share}");
}

#[test]
fn the_interval_covers_beta_1_with_theta_known() {
    assert_coverage(coverage(1.0, true));
}

#[test]
fn the_interval_covers_beta_5_with_theta_known() {
    assert_coverage(coverage(5.0, true));
}

#[test]
fn the_interval_covers_beta_1_with_theta_marginalized() {
    assert_coverage(coverage(1.0, false));
}

#[test]
fn the_interval_covers_beta_5_with_theta_marginalized() {
    assert_coverage(coverage(5.0, false));
}

/// `ℓ(β)` summed by hand from the public literal table: `ln π` per step for a known θ,
/// `ln Σ_θ P0(θ)·Π π` for an unknown one.
fn by_hand(game: &Game, episodes: &[LoggedEpisode<CountChefWorld>], rule: &dyn ChoiceRule) -> f64 {
    let lit = LiteralHuman::new(game.tables(), rule).unwrap();
    let prior = game.tables().prior();
    let pi = |step: &LoggedStep<CountChefWorld>, th: usize| {
        let s = game.state_id(&step.state).unwrap();
        let r = game.robot_action_id(s, &step.robot_action).unwrap().unwrap();
        let h = game.human_action_id(s, &step.human_action).unwrap().unwrap();
        lit.policy(step.turn, s, r).unwrap()[(h.index(), th)]
    };
    let mut total = 0.0;
    for e in episodes {
        total += match &e.objective {
            Some(theta) => {
                let th = game.objective_id(theta).unwrap().index();
                e.steps.iter().map(|s| pi(s, th).ln()).sum::<f64>()
            }
            None => (0..prior.len())
                .map(|th| prior[th] * e.steps.iter().map(|s| pi(s, th)).product::<f64>())
                .sum::<f64>()
                .ln(),
        };
    }
    total
}

#[test]
fn the_likelihood_is_the_literal_tables() {
    let game = table1();
    let data = simulate(&game, &Boltzmann::new(2.0).unwrap(), 40, 7);
    let mut mixed = data.clone();
    for e in mixed.iter_mut().step_by(2) {
        e.objective = None;
    }
    for episodes in [data, mixed] {
        let fd = FitData::new(&game, &episodes).unwrap();
        for beta in [0.3, 1.0, 2.0, 5.0, 20.0] {
            let want = by_hand(&game, &episodes, &Boltzmann::new(beta).unwrap());
            let got = fd.log_likelihood(beta).unwrap();
            assert!((got - want).abs() <= 1e-9 * want.abs(), "β = {beta}: {got} vs {want}");
        }
        let n: usize = episodes.iter().map(|e| e.steps.len()).sum();
        assert_eq!(fd.steps(), n);
        // β = 0 is the uniform human: four actions in every non-terminal state.
        assert!((fd.log_likelihood(0.0).unwrap() + n as f64 * 4f64.ln()).abs() < 1e-9);
        let rational = fd.log_likelihood(f64::INFINITY).unwrap();
        let want = by_hand(&game, &episodes, &Rational);
        assert!(rational == want || (rational - want).abs() <= 1e-9 * want.abs(), "{rational} vs {want}");
    }
}

/// The laws of one fit: the MLE is the best β computed, the interval contains it, and each
/// finite, positive end is where `2·(ℓ(β̂) − ℓ) = χ²₁,0.95`.
fn check_laws(data: &FitData, fit: &BetaFit) {
    assert_eq!(fit.steps, data.steps());
    assert!(fit.lower <= fit.beta && fit.beta <= fit.upper, "{fit:?}");
    assert!(fit.profile.windows(2).all(|w| w[0].0 < w[1].0));
    assert_eq!(fit.profile[0], (0.0, fit.uniform_log_likelihood));
    // At β̂ = ∞ the fit reports ℓ(∞), which a finite β may exceed by up to
    // tol::FIT_LIMIT·(1 + |ℓ(∞)|) (near-ties of Q_lit at finite β).
    let slack = if fit.beta.is_infinite() { cirl::tol::FIT_LIMIT * (1.0 + fit.log_likelihood.abs()) } else { 0.0 };
    for &(_, l) in &fit.profile {
        assert!(l <= fit.log_likelihood + slack, "{l} > ℓ(β̂) = {}", fit.log_likelihood);
    }
    assert!(fit.rational_log_likelihood <= fit.log_likelihood);
    for end in [fit.lower, fit.upper] {
        if end > 0.0 && end.is_finite() {
            let drop = 2.0 * (fit.log_likelihood - data.log_likelihood(end).unwrap());
            assert!(drop <= CHI2_1_95 + 1e-9, "2Δℓ = {drop} at {end}");
            // Just inside: the ends are located to tol::FIT_LOG_BETA = 1e-6 in ln β, so a
            // step of 1e-5 outwards leaves the interval.
            let out = if end < fit.beta { end * (-1e-5f64).exp() } else { end * 1e-5f64.exp() };
            assert!(2.0 * (fit.log_likelihood - data.log_likelihood(out).unwrap()) > CHI2_1_95, "{out}");
        }
    }
}

#[test]
fn the_fit_obeys_its_laws_and_more_data_narrows_the_interval() {
    let game = table1();
    let rule = Boltzmann::new(2.0).unwrap();
    let mut widths = Vec::new();
    for (episodes, known) in [(30, true), (300, true), (30, false), (300, false)] {
        let data = simulate(&game, &rule, episodes, 11);
        let data = if known { data } else { hide(data) };
        let fd = FitData::new(&game, &data).unwrap();
        let fit = fd.fit(&FitOptions::default()).unwrap();
        check_laws(&fd, &fit);
        assert!(fit.beta.is_finite() && fit.upper.is_finite() && fit.lower > 0.0, "{fit:?}");
        assert_eq!((fit.episodes, fit.steps), (episodes, fd.steps()));
        // The log-likelihood at the MLE is at least that of every β on a fine grid.
        for i in 0..=60 {
            let beta = 10f64.powf(-2.0 + i as f64 / 10.0);
            assert!(fd.log_likelihood(beta).unwrap() <= fit.log_likelihood + 1e-9);
        }
        widths.push(fit.upper.ln() - fit.lower.ln());
    }
    // Ten times the data: the interval (in ln β) is narrower, θ known or not.
    assert!(widths[1] < widths[0] && widths[3] < widths[2], "{widths:?}");
}

#[test]
fn data_of_the_rational_human_gives_beta_infinity_with_a_lower_bound() {
    let game = table1();
    for known in [true, false] {
        let data = simulate(&game, &Rational, 50, 3);
        let data = if known { data } else { hide(data) };
        let fd = FitData::new(&game, &data).unwrap();
        let fit = fd.fit(&FitOptions::default()).unwrap();
        assert_eq!((fit.beta, fit.upper), (f64::INFINITY, f64::INFINITY), "{fit:?}");
        assert_eq!(fit.log_likelihood, fit.rational_log_likelihood);
        assert!(fit.lower > 0.0 && fit.lower.is_finite(), "{fit:?}");
        // The lower end is where ℓ is χ²₁,0.95/2 below the rational limit's supremum.
        let drop = 2.0 * (fit.rational_log_likelihood - fd.log_likelihood(fit.lower).unwrap());
        // (to the precision of the bisection, 1e-6 in ln β, times ℓ's slope there)
        assert!((drop - CHI2_1_95).abs() < 1e-3, "{drop}");
        check_laws(&fd, &fit);
        assert!(fit.contains(1e6) && !fit.contains(fit.lower / 2.0));
    }
}

#[test]
fn a_fit_is_deterministic() {
    let game = table1();
    let data = hide(simulate(&game, &Boltzmann::new(5.0).unwrap(), 40, 5));
    let a = fit_beta(&game, &data, &FitOptions::default()).unwrap();
    let b = fit_beta(&game, &data, &FitOptions::default()).unwrap();
    let bits = |f: &BetaFit| {
        let mut v = vec![f.beta, f.lower, f.upper, f.log_likelihood, f.rational_log_likelihood];
        v.extend(f.profile.iter().flat_map(|&(b, l)| [b, l]));
        v.into_iter().map(f64::to_bits).collect::<Vec<_>>()
    };
    assert_eq!(bits(&a), bits(&b));
    assert_eq!(a, b);
}

/// One step of Table 1 in the user's types.
fn step(turn: usize, state: &[u8], robot: CountAction, human: CountAction) -> LoggedStep<CountChefWorld> {
    LoggedStep::new(turn, CountState::Counts(state.to_vec()), robot, human)
}

#[test]
fn an_action_no_rational_human_takes_is_not_zero_evidence() {
    // At (0,2,0) with one turn left, after the robot adds ingredient 2, adding ingredient 1
    // ruins the dish for every recipe: the rational human never does it, whatever θ.
    let game = table1();
    let ruin = step(1, &[0, 2, 0], CountAction::Add(2), CountAction::Add(1));
    let data = [LoggedEpisode::new(None, vec![ruin])];
    let fit = fit_beta(&game, &data, &FitOptions::default()).unwrap();
    assert_eq!(fit.rational_log_likelihood, f64::NEG_INFINITY);
    // The likelihood falls with β: the uniform human is the most likely.
    assert_eq!((fit.beta, fit.lower), (0.0, 0.0), "{fit:?}");
    assert!(fit.upper > 0.0 && fit.upper.is_finite());
    assert_eq!(fit.log_likelihood, 0.25f64.ln());
    let fd = FitData::new(&game, &data).unwrap();
    check_laws(&fd, &fit);
    // Finite at every finite β, even where π underflows to 0 (β·100 > 745).
    // By hand: for the three recipes other than (0,2,1) the non-ruinous actions tie at Q = 0,
    // so ln π = −100β − ln 3; for (0,2,1) waiting is worth 1 and ln π ≈ −101β. Under the
    // uniform prior ℓ(50) = ln(¾·e^{−5000}/3 + ¼·e^{−5050}) = −5000 − ln 4 + O(e^{−50}).
    let l = fd.log_likelihood(50.0).unwrap();
    assert!((l - (-5000.0 - 4f64.ln())).abs() < 1e-9, "{l}");
}

#[test]
fn a_game_without_a_horizon_fits_the_stationary_literal_human() {
    let world = CountChefWorld::table1().with_discount(0.9, None).unwrap();
    let game = CompiledGame::new(&world).unwrap();
    let lit = LiteralHuman::new(game.tables(), &Boltzmann::new(3.0).unwrap()).unwrap();
    let mut human = humans::Literal::new(lit);
    let (mut rng, mut robot) = (seeded(1), RandomRobot { rng: seeded(2), belief: game.tables().prior().clone() });
    let data: Vec<_> = (0..60)
        .map(|k| {
            let theta = game.objectives()[k % 4].clone();
            LoggedEpisode::from(&closed_loop(&game, &mut robot, &mut human, &theta, Some(3), &mut rng).unwrap())
        })
        .collect();
    assert!(data.iter().any(|e| e.steps.iter().any(|s| s.turn == 2)), "turns past 2 are allowed");
    let fit = fit_beta(&game, &data, &FitOptions::default()).unwrap();
    assert!(fit.contains(3.0) && fit.beta.is_finite(), "{fit:?}");
}

#[test]
fn every_bad_input_is_a_typed_error() {
    let game = table1();
    let options = FitOptions::default();
    let good = || step(0, &[0, 0, 0], CountAction::Add(0), CountAction::Add(2));
    let fit = |steps: Vec<LoggedStep<CountChefWorld>>| fit_beta(&game, &[LoggedEpisode::new(None, steps)], &options);
    // No steps at all: no episodes, or episodes without steps.
    for data in [vec![], vec![LoggedEpisode::new(Some(vec![0, 2, 1]), vec![])]] {
        let e = fit_beta(&game, &data, &options).unwrap_err();
        assert!(matches!(e, Error::EmptySet { what: "logged human actions", .. }), "{e}");
    }
    // An objective that is not one of Θ.
    let e = fit_beta(&game, &[LoggedEpisode::new(Some(vec![9, 9, 9]), vec![good()])], &options).unwrap_err();
    assert!(matches!(e, Error::Unknown { what: "objective", .. }), "{e}");
    // A state the game does not have (counts above the cap of 2).
    let e = fit(vec![good(), step(0, &[3, 0, 0], CountAction::Wait, CountAction::Wait)]).unwrap_err();
    assert!(matches!(&e, Error::Unknown { what: "state", label } if label.contains("episode 0, step 1")), "{e}");
    // Actions not in the state's sets, and any action of a terminal state.
    let e = fit(vec![step(0, &[0, 0, 0], CountAction::Add(7), CountAction::Wait)]).unwrap_err();
    assert!(matches!(e, Error::Unknown { what: "robot action", .. }), "{e}");
    let e = fit(vec![step(0, &[0, 0, 0], CountAction::Wait, CountAction::Add(3))]).unwrap_err();
    assert!(matches!(e, Error::Unknown { what: "human action", .. }), "{e}");
    let ruined = LoggedStep::new(1, CountState::Ruined, CountAction::Wait, CountAction::Wait);
    let e = fit(vec![ruined]).unwrap_err();
    assert!(matches!(&e, Error::Unknown { label, .. } if label.contains("terminal")), "{e}");
    // A turn at the horizon (Table 1 has two turns).
    let e = fit(vec![step(2, &[1, 1, 0], CountAction::Wait, CountAction::Wait)]).unwrap_err();
    assert!(matches!(e, Error::IdOutOfRange { what: "turn", index: 2, len: 2 }), "{e}");
    // β must be at least 0; the options are checked.
    let fd = FitData::new(&game, &[LoggedEpisode::new(None, vec![good()])]).unwrap();
    for beta in [-1.0, f64::NAN] {
        assert!(matches!(fd.log_likelihood(beta), Err(Error::InvalidParameter { name: "beta", .. })));
    }
    assert!(FitOptions::default().with_scan(0.0, 1.0, 4).is_err());
    assert!(FitOptions::default().with_scan(1.0, 1e13, 4).is_err()); // above the cap
    assert!(FitOptions::default().with_scan(1e-300, 1e300, 100).is_err()); // too many points
    assert!(FitOptions::default().with_scan(1.0, 10.0, 0).is_err());
    assert!(FitOptions::default().with_cap(10.0).is_err());
    // The work budget: each evaluation's table and likelihood count on the game's.
    let data = simulate(&game, &Boltzmann::new(5.0).unwrap(), 30, 1);
    let small = game.clone().with_limits(Limits::default().with_work(5_000).unwrap());
    let e = fit_beta(&small, &data, &options).unwrap_err();
    assert!(matches!(e, Error::BudgetExceeded { .. }), "{e}");
    let tiny = game.clone().with_limits(Limits::default().with_memory(64).unwrap());
    let e = FitData::new(&tiny, &data).unwrap_err();
    assert!(matches!(e, Error::BudgetExceeded { what: "bytes of the logged steps", .. }), "{e}");
    // A maximum past the cap: data at β = 50 with one mistake (at (0,2,0), after the robot
    // adds ingredient 2, the human who wants (0,2,1) adds 0 instead of waiting: Q 0, not 1),
    // so that ℓ(∞) = −∞ and β̂ is finite, searched only up to β = 1.
    let mut data = simulate(&game, &Boltzmann::new(50.0).unwrap(), 30, 2);
    let mistake = step(1, &[0, 2, 0], CountAction::Add(2), CountAction::Add(0));
    data.push(LoggedEpisode::new(Some(vec![0, 2, 1]), vec![mistake]));
    let unbounded = fit_beta(&game, &data, &options).unwrap();
    assert!(
        unbounded.beta > 1.0 && unbounded.beta.is_finite() && unbounded.rational_log_likelihood == f64::NEG_INFINITY
    );
    let low = FitOptions::default().with_scan(1e-2, 1.0, 4).unwrap().with_cap(1.0).unwrap();
    let e = fit_beta(&game, &data, &low).unwrap_err();
    assert!(matches!(e, Error::NotConverged { .. }), "{e}");
}

/// Logs in the game's own types read back from JSON give the same fit, bit for bit.
#[cfg(feature = "spec")]
#[test]
fn logged_episodes_round_trip_through_json() {
    let game = table1();
    let mut data = simulate(&game, &Boltzmann::new(2.0).unwrap(), 20, 9);
    data[0].objective = None;
    let text = serde_json::to_string(&data).unwrap();
    let back: Vec<LoggedEpisode<CountChefWorld>> = serde_json::from_str(&text).unwrap();
    assert_eq!(back, data);
    let options = FitOptions::default();
    assert_eq!(fit_beta(&game, &back, &options).unwrap(), fit_beta(&game, &data, &options).unwrap());
    assert!(text.starts_with(r#"[{"objective":null,"steps":[{"turn":0,"state":{"Counts":[0,0,0]}"#), "{text:.120}");
}

/// On random games (state-dependent action sets, stochastic transitions, terminal states,
/// priors with zeros, forced moves), data of the literal human at any β fits, and every fit
/// obeys its laws.
#[cfg(feature = "proptest")]
mod random_games {
    use super::*;
    use cirl::proptest::prelude::*;
    use cirl::testing::{self, RandomGameConfig};

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(48))]
        #[test]
        fn every_fit_obeys_its_laws(
            game in testing::random_game(&RandomGameConfig::default().with_horizon(3)),
            beta in prop_oneof![Just(0.5), Just(3.0), Just(f64::INFINITY)],
            known in any::<bool>(),
            seed in 0u64..1000,
        ) {
            let game = CompiledGame::new(&game).unwrap();
            let rule: Box<dyn ChoiceRule> =
                if beta.is_infinite() { Box::new(Rational) } else { Box::new(Boltzmann::new(beta).unwrap()) };
            let data = simulate(&game, rule.as_ref(), 30, seed);
            let data = if known { data } else { data.into_iter().map(LoggedEpisode::without_objective).collect() };
            // A game whose start is terminal logs no step.
            prop_assume!(data.iter().any(|e| !e.steps.is_empty()));
            let fd = FitData::new(&game, &data).unwrap();
            let fit = fd.fit(&FitOptions::default()).unwrap();
            check_laws(&fd, &fit);
            if beta.is_infinite() {
                // The rational human's data has positive likelihood in the rational limit.
                prop_assert!(fit.rational_log_likelihood.is_finite(), "{fit:?}");
            }
        }
    }
}
