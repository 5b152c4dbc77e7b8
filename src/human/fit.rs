//! Fitting the human's rationality β from logged play: the maximum-likelihood β of the
//! time-indexed literal Boltzmann human (eq. 1 on `Q_lit`, [`HumanModel::literal`](super::HumanModel::literal)),
//! with its 95 % likelihood-ratio interval.
//!
//! # The likelihood
//! A logged episode is its objective θ, when it is known, and its steps: the turn `t`, the
//! state `s`, the robot's action `a_R` and the human's answer `a_H`. With
//! `π_β(a_H | t, s, a_R; θ) ∝ exp(β·Q_lit,t(s, a_H, a_R; θ))` ([`LiteralHuman::new`] with
//! [`Boltzmann`]`(β)`), the log-likelihood of the data is
//!
//! ```text
//! ℓ(β) = Σ_{episodes, θ known}   Σ_steps ln π_β(a_H | t, s, a_R; θ)
//!      + Σ_{episodes, θ unknown} ln Σ_θ P0(θ)·Π_steps π_β(a_H | t, s, a_R; θ)
//! ```
//!
//! θ is fixed within an episode, so an episode whose θ is unknown is one mixture over the
//! game's prior `P0` ([`Tables::prior`]; [`CompiledGame::with_prior`] sets another). The
//! robot's choices and nature's transitions do not depend on β or on θ given what was
//! logged (the robot does not see θ), so they are the same factor at every β and drop out
//! of every likelihood ratio. `ℓ(0)` is the uniform human's, `−Σ_steps ln |A_H(s)|`, and
//! `ℓ(∞)` the rational human's ([`Rational`]: uniform over the argmax of `Q_lit`), which is
//! `−∞` when the rational human could not have played some episode: under its θ, or, when
//! θ is unknown, under every θ of positive prior.
//!
//! # The interval
//! The 95 % likelihood-ratio interval is the set `{β ≥ 0 : 2·(ℓ(β̂) − ℓ(β)) ≤ χ²₁,0.95}`,
//! [`CHI2_1_95`] = 3.841458820694124, or rather the part of it around β̂ (the set is an
//! interval whenever ℓ is unimodal). When ℓ is still increasing at the top of the search and
//! the rational limit is at least as likely as every β scanned, the supremum of ℓ is `ℓ(∞)`:
//! the fit reports β̂ = ∞, the interval `[lower, ∞]` with `ℓ(lower) = ℓ(∞) − χ²₁,0.95/2`.
//!
//! Every `ln π_β` is computed from `Q_lit` in the log domain, so `ℓ(β)` is finite for every
//! finite β (where `π_β` itself may underflow to 0): data never has zero likelihood at a
//! finite β, and data the rational human could not have produced, under any θ, is an
//! ordinary fit with `ℓ(∞) = −∞` and a finite β̂, not an [`Error::ZeroEvidence`].

use std::ops::Range;
use std::sync::Arc;

use super::literal::{LazyLiteral, LiteralHuman, LiteralSource};
use super::rules::{Boltzmann, ChoiceRule, Rational, log_softmax_at};
use crate::error::{Error, Result, check_param};
use crate::game::{CirlGame, CompiledGame, Episode, Tables, Views};
use crate::limits::{Limits, Meter, bytes};
use crate::tol;

/// χ²₁,0.95, the 95 % quantile of the χ² distribution with one degree of freedom: the
/// likelihood-ratio interval of a fit is `{β : 2·(ℓ(β̂) − ℓ(β)) ≤ CHI2_1_95}`.
pub const CHI2_1_95: f64 = 3.841458820694124;

/// One logged turn, in the game's own types: at turn `turn` in `state` the robot played
/// `robot_action` and the human answered `human_action`.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(bound(
        serialize = "G::State: serde::Serialize, G::HumanAction: serde::Serialize, G::RobotAction: serde::Serialize",
        deserialize = "G::State: serde::Deserialize<'de>, G::HumanAction: serde::Deserialize<'de>, G::RobotAction: serde::Deserialize<'de>"
    ))
)]
#[non_exhaustive]
pub struct LoggedStep<G: CirlGame> {
    /// The turn, from 0 (below the game's horizon, if it has one).
    pub turn: usize,
    /// The state at the start of the turn.
    pub state: G::State,
    /// The robot's action.
    pub robot_action: G::RobotAction,
    /// The human's answer, one of `A_H(state)`.
    pub human_action: G::HumanAction,
}

impl<G: CirlGame> LoggedStep<G> {
    /// The step of turn `turn` in `state`: the robot played `robot_action`, the human
    /// `human_action`.
    pub fn new(turn: usize, state: G::State, robot_action: G::RobotAction, human_action: G::HumanAction) -> Self {
        Self { turn, state, robot_action, human_action }
    }
}

/// One logged episode: the human's objective θ if it is known (it is the same for all of
/// the episode's steps), and the steps. An episode's steps need not be a whole episode or
/// start at turn 0.
///
/// With the `serde` feature it reads from and writes to any serde format, in the game's
/// own types (`{"objective": …, "steps": [{"turn": …, "state": …, "robot_action": …,
/// "human_action": …}]}`), so that logs can be stored and read back.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(bound(
        serialize = "G::State: serde::Serialize, G::HumanAction: serde::Serialize, G::RobotAction: serde::Serialize, G::Objective: serde::Serialize",
        deserialize = "G::State: serde::Deserialize<'de>, G::HumanAction: serde::Deserialize<'de>, G::RobotAction: serde::Deserialize<'de>, G::Objective: serde::Deserialize<'de>"
    ))
)]
#[non_exhaustive]
pub struct LoggedEpisode<G: CirlGame> {
    /// θ, or `None` where it is unknown (then marginalized under the game's prior).
    pub objective: Option<G::Objective>,
    /// The logged turns.
    pub steps: Vec<LoggedStep<G>>,
}

impl<G: CirlGame> LoggedEpisode<G> {
    /// An episode of objective `objective` (`None`: unknown) with `steps`.
    pub fn new(objective: Option<G::Objective>, steps: Vec<LoggedStep<G>>) -> Self {
        Self { objective, steps }
    }

    /// The same steps with the objective forgotten.
    pub fn without_objective(self) -> Self {
        Self { objective: None, ..self }
    }
}

impl<G: CirlGame> From<&Episode<G>> for LoggedEpisode<G> {
    /// The turns of a simulated episode ([`closed_loop`](crate::eval::closed_loop),
    /// [`rollout`](crate::eval::rollout)), with its objective known.
    fn from(episode: &Episode<G>) -> Self {
        let steps = episode
            .steps
            .iter()
            .map(|s| LoggedStep::new(s.turn, s.state.clone(), s.robot_action.clone(), s.human_action.clone()))
            .collect();
        Self { objective: Some(episode.objective.clone()), steps }
    }
}

/// How [`fit_beta`] searches. The search runs on `ln β`: a scan of `per_decade` points a
/// decade over `[min_beta, max_beta]` (extended by decades up to `cap` while ℓ is still
/// increasing at its top), Brent's method around the best point, and bisection for each
/// end of the interval, to [`tol::FIT_LOG_BETA`] in `ln β`. It is deterministic.
///
/// # Example
/// ```
/// use cirl::human::FitOptions;
/// let o = FitOptions::default();
/// assert_eq!((o.min_beta(), o.max_beta(), o.per_decade(), o.cap()), (1e-2, 1e3, 4, 1e12));
/// let wide = FitOptions::default().with_scan(1e-4, 1e5, 2)?.with_cap(1e15)?;
/// assert_eq!(wide.per_decade(), 2);
/// assert!(FitOptions::default().with_scan(1.0, 0.5, 4).is_err());
/// # Ok::<(), cirl::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FitOptions {
    min_beta: f64,
    max_beta: f64,
    per_decade: usize,
    cap: f64,
}

impl Default for FitOptions {
    /// The scan `[0.01, 1000]` at 4 points a decade (21 points), extended up to β = 10^12:
    /// for rewards of order 1 that is from nearly uniform to nearly rational.
    fn default() -> Self {
        Self { min_beta: 1e-2, max_beta: 1e3, per_decade: 4, cap: 1e12 }
    }
}

impl FitOptions {
    /// The most points a scan may have.
    pub const MAX_SCAN_POINTS: usize = 10_000;

    /// The scan: `per_decade` points a decade from `min_beta` to `max_beta`. A game whose
    /// rewards are much larger or smaller than 1 wants a scan shifted by their scale.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] unless `0 < min_beta < max_beta ≤ cap` are finite and
    /// `1 ≤ per_decade` with at most [`MAX_SCAN_POINTS`](Self::MAX_SCAN_POINTS) points.
    pub fn with_scan(self, min_beta: f64, max_beta: f64, per_decade: usize) -> Result<Self> {
        check_param(min_beta.is_finite() && min_beta > 0.0, "min_beta", min_beta, "a finite β > 0")?;
        let ok = max_beta.is_finite() && max_beta > min_beta && max_beta <= self.cap;
        check_param(ok, "max_beta", max_beta, "a finite β above min_beta and at most the cap")?;
        let points = (max_beta / min_beta).log10() * per_decade as f64 + 1.0;
        let expected = "at least 1 point a decade and at most FitOptions::MAX_SCAN_POINTS points";
        let ok = per_decade >= 1 && points <= Self::MAX_SCAN_POINTS as f64;
        check_param(ok, "per_decade", per_decade as f64, expected)?;
        Ok(Self { min_beta, max_beta, per_decade, ..self })
    }

    /// The largest β the search extends its scan to while ℓ is still increasing.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] unless `cap` is finite and at least the scan's top.
    pub fn with_cap(self, cap: f64) -> Result<Self> {
        check_param(cap.is_finite() && cap >= self.max_beta, "cap", cap, "a finite β at least the scan's max_beta")?;
        Ok(Self { cap, ..self })
    }

    /// The scan's lowest β.
    pub fn min_beta(&self) -> f64 {
        self.min_beta
    }

    /// The scan's highest β.
    pub fn max_beta(&self) -> f64 {
        self.max_beta
    }

    /// Points a decade.
    pub fn per_decade(&self) -> usize {
        self.per_decade
    }

    /// The largest β the scan is extended to.
    pub fn cap(&self) -> f64 {
        self.cap
    }

    /// The scan's points, `min_beta·10^(i/per_decade)` up to `max_beta`, which is the last.
    fn scan(&self) -> Vec<f64> {
        let k = self.per_decade as f64;
        let n = ((self.max_beta / self.min_beta).log10() * k - 1e-9).ceil().max(1.0) as usize;
        let mut points: Vec<f64> = (0..n).map(|i| self.min_beta * 10f64.powf(i as f64 / k)).collect();
        points.retain(|&b| b < self.max_beta);
        points.push(self.max_beta);
        points
    }
}

/// The result of [`fit_beta`].
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct BetaFit {
    /// The maximum-likelihood β̂: `f64::INFINITY` when the likelihood is largest in the
    /// rational limit, 0 when the uniform human is the most likely.
    pub beta: f64,
    /// The lower end of the 95 % likelihood-ratio interval (0 when the uniform human is in
    /// it).
    pub lower: f64,
    /// The upper end (`f64::INFINITY` when ℓ stays within `χ²₁,0.95/2` of its maximum as
    /// β → ∞).
    pub upper: f64,
    /// `ℓ(β̂)`, the largest log-likelihood (the supremum `ℓ(∞)` when β̂ = ∞).
    pub log_likelihood: f64,
    /// `ℓ(0)`, the uniform human's log-likelihood.
    pub uniform_log_likelihood: f64,
    /// `ℓ(∞)`, the rational human's (`−∞` if she never takes some logged action).
    pub rational_log_likelihood: f64,
    /// The logged human actions.
    pub steps: usize,
    /// The logged episodes.
    pub episodes: usize,
    /// The log-likelihoods computed, `ℓ(0)` and `ℓ(∞)` included; each other one is a
    /// backward induction of the literal table.
    pub evaluations: usize,
    /// Every finite `(β, ℓ(β))` computed, in increasing β (from `β = 0`).
    pub profile: Vec<(f64, f64)>,
}

impl BetaFit {
    /// Whether `beta` is in the interval `[lower, upper]`.
    pub fn contains(&self, beta: f64) -> bool {
        self.lower <= beta && beta <= self.upper
    }
}

/// One logged step in ids.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Obs {
    turn: usize,
    state: usize,
    robot: usize,
    human: usize,
}

/// Logged episodes converted to the game's ids once, ready for [`log_likelihood`](Self::log_likelihood)
/// and [`fit`](Self::fit). [`fit_beta`] is `FitData::new` then `fit`.
///
/// # Example
/// ```
/// use cirl::prelude::*;
/// use cirl::domains::{CountAction, CountState};
/// use cirl::human::{FitData, LoggedEpisode, LoggedStep};
/// let game = CompiledGame::new(&CountChefWorld::table1())?;
/// let s0 = CountState::Counts(vec![0, 0, 0]);
/// // The robot adds ingredient 0, the human ingredient 2; her recipe is (1,0,2).
/// let step = LoggedStep::new(0, s0, CountAction::Add(0), CountAction::Add(2));
/// let data = FitData::new(&game, &[LoggedEpisode::new(Some(vec![1, 0, 2]), vec![step])])?;
/// assert_eq!(data.steps(), 1);
/// // The uniform human takes it with probability 1/4 (four human actions).
/// assert!((data.log_likelihood(0.0)? - 0.25f64.ln()).abs() < 1e-15);
/// // For (1,0,2) it is one of the rational human's two best actions: waiting is the other,
/// // as both agents can still add ingredient 2 in the last turn.
/// assert_eq!(data.log_likelihood(f64::INFINITY)?, 0.5f64.ln());
/// assert!(data.log_likelihood(5.0)? > data.log_likelihood(1.0)?);
/// # Ok::<(), cirl::Error>(())
/// ```
#[derive(Debug, Clone)]
pub struct FitData {
    tables: Arc<Tables>,
    limits: Limits,
    /// Each episode's objective (`None`: unknown) and its range in `steps`.
    episodes: Vec<(Option<usize>, Range<usize>)>,
    steps: Vec<Obs>,
    /// `ℓ(0) = −Σ ln |A_H(s)|`.
    uniform: f64,
}

impl FitData {
    /// Converts `episodes` to the game's ids. A known θ may have prior 0 (its episodes'
    /// likelihood does not read the prior); an unknown one is marginalized over the θ of
    /// positive prior.
    ///
    /// # Errors
    /// - [`Error::EmptySet`] (`"logged human actions"`) if the episodes have no step;
    /// - [`Error::Unknown`] for an objective not in Θ (`"objective"`), a state the game
    ///   does not have (`"state"`), or an action not in the state's `A_R(s)` (`"robot
    ///   action"`) or `A_H(s)` (`"human action"`, which is every action of a terminal
    ///   state); the label names the episode and the step;
    /// - [`Error::IdOutOfRange`] (`"turn"`) for a turn at or past the game's horizon. A game
    ///   without a horizon (γ < 1) has the stationary literal table, the same at every turn
    ///   ([`LiteralHuman::new`]), so any turn is allowed there;
    /// - [`Error::BudgetExceeded`] if the steps in ids would not fit in the game's memory
    ///   budget (checked before they are stored).
    pub fn new<G: CirlGame>(game: &CompiledGame<G>, episodes: &[LoggedEpisode<G>]) -> Result<Self> {
        let tables = Arc::clone(game.tables());
        let limits = *game.limits();
        let n: usize = episodes.iter().fold(0usize, |n, e| n.saturating_add(e.steps.len()));
        let size = bytes::<Obs>(n as f64) + bytes::<(Option<usize>, Range<usize>)>(episodes.len() as f64);
        limits.check_memory("bytes of the logged steps", size)?;
        if n == 0 {
            return Err(Error::EmptySet { what: "logged human actions", context: None });
        }
        let (mut ids, mut steps, mut uniform) = (Vec::with_capacity(episodes.len()), Vec::with_capacity(n), 0.0);
        for (e, episode) in episodes.iter().enumerate() {
            let objective = episode.objective.as_ref().map(|theta| crate::game::require_objective(game, theta));
            let objective = objective.transpose()?.map(|o| o.index());
            let start = steps.len();
            for (k, step) in episode.steps.iter().enumerate() {
                let obs = Self::step(game, &tables, step, e, k)?;
                uniform -= (tables.nh(obs.state) as f64).ln();
                steps.push(obs);
            }
            ids.push((objective, start..steps.len()));
        }
        Ok(Self { tables, limits, episodes: ids, steps, uniform })
    }

    /// One step in ids, checked.
    fn step<G: CirlGame>(
        game: &CompiledGame<G>,
        tables: &Tables,
        step: &LoggedStep<G>,
        e: usize,
        k: usize,
    ) -> Result<Obs> {
        let at = |label: String| format!("{label} (episode {e}, step {k})");
        let s = game
            .state_id(&step.state)
            .ok_or_else(|| Error::Unknown { what: "state", label: at(format!("{:?}", step.state)) })?;
        if let Some(h) = tables.horizon() {
            crate::error::check_id("turn", step.turn, h)?;
        }
        let terminal = if tables.terminal_at(s.index()) { ", a terminal state" } else { "" };
        let r = game.robot_action_id(s, &step.robot_action)?.ok_or_else(|| Error::Unknown {
            what: "robot action",
            label: at(format!("{:?} in state {:?}{terminal}", step.robot_action, step.state)),
        })?;
        let h = game.human_action_id(s, &step.human_action)?.ok_or_else(|| Error::Unknown {
            what: "human action",
            label: at(format!("{:?} in state {:?}{terminal}", step.human_action, step.state)),
        })?;
        Ok(Obs { turn: step.turn, state: s.index(), robot: r.index(), human: h.index() })
    }

    /// The logged human actions.
    pub fn steps(&self) -> usize {
        self.steps.len()
    }

    /// The logged episodes.
    pub fn episodes(&self) -> usize {
        self.episodes.len()
    }

    /// `ℓ(β)` (the [module](self) docs give the formula): β = 0 is the uniform human,
    /// β = `f64::INFINITY` the rational one ([`Rational`]), any other β the literal table of
    /// [`Boltzmann`]`(β)`.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] (`"beta"`) for a negative or NaN β; the errors of the
    /// literal table ([`LiteralHuman::new`], within the game's limits).
    pub fn log_likelihood(&self, beta: f64) -> Result<f64> {
        check_param(beta >= 0.0, "beta", beta, "β ≥ 0 (0: uniform, ∞: rational)")?;
        Ok(self.evaluate(beta)?.0)
    }

    /// `ℓ(β)` and the entries of the literal table computed for it.
    fn evaluate(&self, beta: f64) -> Result<(f64, u64)> {
        if beta == 0.0 {
            return Ok((self.uniform, 0));
        }
        let rule: Arc<dyn ChoiceRule> =
            if beta == f64::INFINITY { Arc::new(Rational) } else { Arc::new(Boltzmann::new(beta)?) };
        let table = Table::new(&self.tables, rule, &self.limits)?;
        let source = table.source(&self.tables);
        let nt = self.tables.num_objectives();
        let value = if beta == f64::INFINITY {
            self.sum(|o, th| {
                let p = source.policy_block(o.turn, o.state, o.robot)?[th * self.tables.nh(o.state) + o.human];
                Ok(p.ln())
            })?
        } else {
            self.sum(|o, th| {
                let nh = self.tables.nh(o.state);
                let q = &source.q_block(o.turn, o.state, o.robot)?[th * nh..(th + 1) * nh];
                Ok(log_softmax_at(beta, q, o.human))
            })?
        };
        let evaluated = (self.steps.len() * nt) as u64;
        Ok((value, table.entries(&self.tables).saturating_add(evaluated)))
    }

    /// `Σ` over episodes of their log-likelihood, from `ln π(a_H | step; θ)`.
    fn sum(&self, log_pi: impl Fn(&Obs, usize) -> Result<f64>) -> Result<f64> {
        let prior = self.tables.prior();
        let mut mixture = vec![0.0; self.tables.num_objectives()];
        let mut total = 0.0;
        for (objective, range) in &self.episodes {
            let steps = &self.steps[range.clone()];
            match *objective {
                Some(th) => {
                    for o in steps {
                        total += log_pi(o, th)?;
                    }
                }
                None => {
                    // ln Σ_θ P0(θ)·Π π, as a log-sum-exp over the θ of positive prior.
                    for (th, m) in mixture.iter_mut().enumerate() {
                        *m = f64::NEG_INFINITY;
                        if prior[th] > 0.0 {
                            let mut acc = prior[th].ln();
                            for o in steps {
                                acc += log_pi(o, th)?;
                            }
                            *m = acc;
                        }
                    }
                    let top = mixture.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                    if top == f64::NEG_INFINITY {
                        total = f64::NEG_INFINITY;
                    } else {
                        total += top + mixture.iter().map(|&m| (m - top).exp()).sum::<f64>().ln();
                    }
                }
            }
        }
        Ok(total)
    }

    /// The maximum-likelihood β and its interval ([`fit_beta`]).
    ///
    /// # Errors
    /// As [`fit_beta`].
    pub fn fit(&self, options: &FitOptions) -> Result<BetaFit> {
        let mut search = Search {
            data: self,
            profile: Vec::new(),
            evaluations: 0,
            work: self.limits.work_meter("steps of fitting β (literal tables and likelihoods)"),
        };
        search.eval(0.0)?;
        let rational = search.eval(f64::INFINITY)?;
        for beta in options.scan() {
            search.eval(beta)?;
        }
        let near = |l: f64| rational.is_finite() && (l - rational).abs() <= tol::FIT_LIMIT * (1.0 + rational.abs());
        // Extend the scan by decades while ℓ is still increasing at its top and has not
        // reached its rational limit.
        loop {
            let (top, l) = search.top();
            if search.argmax() + 1 < search.profile.len() || near(l) || top >= options.cap {
                break;
            }
            search.eval((top * 10.0).min(options.cap))?;
        }
        let half = CHI2_1_95 / 2.0;
        let best = search.best().1;
        if rational.is_finite() && rational >= best - tol::FIT_LIMIT * (1.0 + rational.abs()) {
            let lower = search.lower_end(rational - half, f64::INFINITY, options, near)?;
            return Ok(search.finish((f64::INFINITY, rational), lower, f64::INFINITY, rational));
        }
        let i = search.argmax();
        if i + 1 == search.profile.len() {
            return Err(not_converged("the maximum-likelihood β", options.cap, &search));
        }
        // Refine around the best point: Brent's method on ln β, or on β next to β = 0.
        let (lo, x, hi) = (search.profile[i.saturating_sub(1)].0, search.profile[i].0, search.profile[i + 1].0);
        let fx = search.profile[i].1;
        if i <= 1 {
            search.brent((0.0, x, hi), fx, tol::FIT_LOG_BETA * hi, |u| u)?;
        } else {
            search.brent((lo.ln(), x.ln(), hi.ln()), fx, tol::FIT_LOG_BETA, f64::exp)?;
        }
        let best = search.best();
        let target = best.1 - half;
        let lower = search.lower_end(target, best.0, options, near)?;
        let upper = search.upper_end(target, best.0, options, rational, near)?;
        Ok(search.finish(best, lower, upper, rational))
    }
}

/// The maximum-likelihood β of the time-indexed literal Boltzmann human from `episodes`,
/// with its 95 % likelihood-ratio interval (the [module](self) docs give the formulas).
///
/// `ℓ(β)` is computed at the scan's points of `options`, refined around the best, and the
/// interval's ends are found by bisection; β = 0 (uniform) and β = ∞ (rational) are
/// candidates too. Each finite β > 0 is one backward induction of the literal table, read
/// only where the data and what it depends on need it (the lazy table POMCP uses, the
/// same numbers as [`LiteralHuman::new`]). Its steps and the likelihood's, `|steps|·|Θ|` an
/// evaluation, are counted on the game's work budget.
///
/// # Errors
/// - those of [`FitData::new`] (no steps, an unknown label, a turn past the horizon);
/// - [`Error::BudgetExceeded`] if a literal table does not fit in the game's memory budget
///   or the fit passes its work budget ([`CompiledGame::with_limits`]);
/// - [`Error::NotConverged`] if ℓ is still increasing at `options.cap()` while the rational
///   human is less likely than the best β found (the maximum is past the cap: raise it
///   with [`FitOptions::with_cap`]), or an end of the interval is past it;
/// - the literal table's errors ([`Error::NonFinite`] for rewards that overflow; for a game
///   without a horizon, [`Error::NotConverged`] of its value iteration).
///
/// # Example
/// Data from Table 1 (`CountChefWorld::table1()`) simulated with a literal human at
/// β = 5, each episode's robot the literal-IRL robot of the exact solver:
/// ```
/// use cirl::prelude::*;
/// use cirl::eval::{closed_loop, humans, seeded};
/// use cirl::human::{FitOptions, LoggedEpisode, fit_beta};
/// let game = CompiledGame::new(&CountChefWorld::table1())?;
/// let beta = Boltzmann::new(5.0)?;
/// let irl = ExactSolver::new(HumanModel::literal(beta)).solve(&game, Run::default())?;
/// let mut human = humans::Literal::new(LiteralHuman::new(game.tables(), &beta)?);
/// let mut rng = seeded(1);
/// let mut episodes = Vec::new();
/// for k in 0..100 {
///     let recipe = game.objectives()[k % 4].clone();
///     let ep = closed_loop(&game, &mut BeliefRobot::new(&irl), &mut human, &recipe, None, &mut rng)?;
///     episodes.push(LoggedEpisode::from(&ep));
/// }
/// let fit = fit_beta(&game, &episodes, &FitOptions::default())?;
/// assert!(fit.contains(5.0) && fit.beta.is_finite() && fit.upper.is_finite());
/// // With the recipes forgotten, the fit marginalizes them under the prior.
/// let hidden: Vec<_> = episodes.into_iter().map(LoggedEpisode::without_objective).collect();
/// let marginal = fit_beta(&game, &hidden, &FitOptions::default())?;
/// assert!(marginal.contains(5.0));
/// # Ok::<(), cirl::Error>(())
/// ```
pub fn fit_beta<G: CirlGame>(
    game: &CompiledGame<G>,
    episodes: &[LoggedEpisode<G>],
    options: &FitOptions,
) -> Result<BetaFit> {
    FitData::new(game, episodes)?.fit(options)
}

/// The literal table of one β: lazy for a game with a horizon, the stationary one without.
enum Table {
    Lazy(LazyLiteral),
    Stationary(LiteralHuman),
}

impl Table {
    fn new(tables: &Tables, rule: Arc<dyn ChoiceRule>, limits: &Limits) -> Result<Self> {
        match tables.horizon() {
            Some(_) => Ok(Self::Lazy(LazyLiteral::new(tables, rule, limits)?)),
            None => Ok(Self::Stationary(LiteralHuman::new_in(tables, rule.as_ref(), limits)?)),
        }
    }

    fn source<'a>(&'a self, tables: &'a Tables) -> LiteralSource<'a> {
        match self {
            Self::Lazy(lazy) => LiteralSource::Lazy(lazy, tables),
            Self::Stationary(table) => LiteralSource::Table(table),
        }
    }

    /// The entries computed: the lazy blocks read, or each sweep of the value iteration.
    fn entries(&self, tables: &Tables) -> u64 {
        match self {
            Self::Lazy(lazy) => lazy.computed_entries(),
            Self::Stationary(table) => {
                (table.sweeps().max(1) as u64).saturating_mul((tables.num_pairs() * tables.num_objectives()) as u64)
            }
        }
    }
}

/// A fit's search: every `(β, ℓ(β))` computed, in increasing β.
struct Search<'a> {
    data: &'a FitData,
    profile: Vec<(f64, f64)>,
    evaluations: usize,
    work: Meter,
}

impl Search<'_> {
    /// `ℓ(β)`, computed once per β; the finite ones go into the profile.
    fn eval(&mut self, beta: f64) -> Result<f64> {
        let at = self.profile.binary_search_by(|p| p.0.total_cmp(&beta));
        if let Ok(i) = at {
            return Ok(self.profile[i].1);
        }
        let (value, work) = self.data.evaluate(beta)?;
        self.work.add(work)?;
        self.evaluations += 1;
        if let (Err(i), true) = (at, beta.is_finite()) {
            self.profile.insert(i, (beta, value));
        }
        Ok(value)
    }

    /// The highest β computed and its ℓ.
    fn top(&self) -> (f64, f64) {
        self.profile[self.profile.len() - 1]
    }

    /// The index of the largest ℓ (the first, at equal values).
    fn argmax(&self) -> usize {
        crate::prob::first_max(self.profile.iter().map(|p| p.1))
    }

    fn best(&self) -> (f64, f64) {
        self.profile[self.argmax()]
    }

    /// Brent's minimization of `−ℓ(to_beta(u))` on `[a, b]` from `x`, where `ℓ = lx`, to
    /// `tol` in `u`. Every point goes into the profile.
    #[allow(clippy::float_cmp)] // the identity of Brent's points, as the method compares them
    fn brent(&mut self, (a, x, b): (f64, f64, f64), lx: f64, tol: f64, to_beta: impl Fn(f64) -> f64) -> Result<()> {
        const GOLD: f64 = 0.381_966_011_250_105_1; // (3 − √5)/2
        let (mut a, mut b, mut x, mut fx) = (a, b, x, -lx);
        let (mut w, mut v, mut fw, mut fv) = (x, x, fx, fx);
        let (mut d, mut e) = (0.0f64, 0.0f64);
        for _ in 0..100 {
            let mid = 0.5 * (a + b);
            let tol2 = 2.0 * tol;
            if (x - mid).abs() <= tol2 - 0.5 * (b - a) {
                break;
            }
            let mut golden = true;
            if e.abs() > tol {
                // A parabola through x, w and v.
                let r = (x - w) * (fx - fv);
                let mut q = (x - v) * (fx - fw);
                let mut p = (x - v) * q - (x - w) * r;
                q = 2.0 * (q - r);
                if q > 0.0 {
                    p = -p;
                }
                q = q.abs();
                if p.abs() < (0.5 * q * e).abs() && p > q * (a - x) && p < q * (b - x) {
                    e = d;
                    d = p / q;
                    let u = x + d;
                    if u - a < tol2 || b - u < tol2 {
                        d = tol.copysign(mid - x);
                    }
                    golden = false;
                }
            }
            if golden {
                e = if x >= mid { a - x } else { b - x };
                d = GOLD * e;
            }
            let u = if d.abs() >= tol { x + d } else { x + tol.copysign(d) };
            let fu = -self.eval(to_beta(u))?;
            if fu <= fx {
                if u >= x {
                    a = x
                } else {
                    b = x
                }
                (v, fv, w, fw, x, fx) = (w, fw, x, fx, u, fu);
            } else {
                if u < x {
                    a = u
                } else {
                    b = u
                }
                if fu <= fw || w == x {
                    (v, fv, w, fw) = (w, fw, u, fu);
                } else if fu <= fv || v == x || v == w {
                    (v, fv) = (u, fu);
                }
            }
        }
        Ok(())
    }

    /// The lower end of the interval `{ℓ ≥ target}` below `best`: 0 if no β below it is
    /// outside, else the crossing between the largest outside and the next point.
    fn lower_end(&mut self, target: f64, best: f64, options: &FitOptions, near: impl Fn(f64) -> bool) -> Result<f64> {
        loop {
            let outside = self.profile.iter().rposition(|p| p.0 < best && p.1 < target);
            match outside {
                None => return Ok(0.0),
                Some(j) if j + 1 < self.profile.len() => {
                    let (out, inside) = (self.profile[j].0, self.profile[j + 1].0);
                    return self.bisect(inside, out, target);
                }
                // β̂ = ∞ and ℓ is still below the target at the top: extend the scan.
                Some(_) => {
                    let (top, l) = self.top();
                    if top >= options.cap || near(l) {
                        return Err(not_converged("the lower end of β's interval", options.cap, self));
                    }
                    self.eval((top * 10.0).min(options.cap))?;
                }
            }
        }
    }

    /// The upper end of the interval `{ℓ ≥ target}` above a finite `best`: the first
    /// crossing above it, or ∞ if ℓ stays above the target up to its rational limit.
    fn upper_end(
        &mut self,
        target: f64,
        best: f64,
        options: &FitOptions,
        rational: f64,
        near: impl Fn(f64) -> bool,
    ) -> Result<f64> {
        loop {
            if let Some(j) = self.profile.iter().position(|p| p.0 > best && p.1 < target) {
                let (inside, out) = (self.profile[j - 1].0, self.profile[j].0);
                return self.bisect(inside, out, target);
            }
            let (top, l) = self.top();
            if near(l) || top >= options.cap {
                return if rational >= target {
                    Ok(f64::INFINITY)
                } else {
                    Err(not_converged("the upper end of β's interval", options.cap, self))
                };
            }
            self.eval((top * 10.0).min(options.cap))?;
        }
    }

    /// The crossing of `ℓ = target` between `inside` (ℓ ≥ target) and `outside` (ℓ <
    /// target), by bisection on ln β to [`tol::FIT_LOG_BETA`] (on β while the outside point
    /// is β = 0, down to `tol::FIT_LOG_BETA` times the start): the last inside point.
    fn bisect(&mut self, mut inside: f64, mut outside: f64, target: f64) -> Result<f64> {
        let start = inside;
        for _ in 0..200 {
            let mid = if outside == 0.0 {
                // The crossing is within `start·tol` of 0.
                if inside <= tol::FIT_LOG_BETA * start {
                    break;
                }
                0.5 * inside
            } else {
                if (inside.ln() - outside.ln()).abs() <= tol::FIT_LOG_BETA {
                    break;
                }
                (inside * outside).sqrt()
            };
            if self.eval(mid)? >= target {
                inside = mid;
            } else {
                outside = mid;
            }
        }
        Ok(inside)
    }

    fn finish(self, (beta, log_likelihood): (f64, f64), lower: f64, upper: f64, rational: f64) -> BetaFit {
        BetaFit {
            beta,
            lower,
            upper,
            log_likelihood,
            uniform_log_likelihood: self.data.uniform,
            rational_log_likelihood: rational,
            steps: self.data.steps.len(),
            episodes: self.data.episodes.len(),
            evaluations: self.evaluations,
            profile: self.profile,
        }
    }
}

/// [`Error::NotConverged`]: `what` is past the cap.
fn not_converged(what: &'static str, cap: f64, search: &Search<'_>) -> Error {
    let (top, l) = search.top();
    Error::NotConverged {
        what,
        context: Some(format!("ℓ(β) = {l} still increasing at β = {top:e}, the cap {cap:e} (FitOptions::with_cap)")),
        iterations: search.evaluations,
        residual: f64::NAN,
    }
}
