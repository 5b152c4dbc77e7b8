//! Random small finite CIRL games.

use proptest::prelude::*;

use crate::game::{TabularGame, TabularState, transpose};

/// The shape of the games [`random_game`] generates, validated when set.
///
/// # Example
/// ```
/// use cirl::testing::RandomGameConfig;
/// let c = RandomGameConfig::default().with_states(5).with_objectives(3).with_horizon(2);
/// assert_eq!((c.states(), c.objectives(), c.horizon()), (5, 3, 2));
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct RandomGameConfig {
    states: usize,
    actions: usize,
    objectives: usize,
    horizon: usize,
    successors: usize,
    terminal: f64,
    discounted: bool,
}

impl Default for RandomGameConfig {
    /// At most 4 states, 3 human and 3 robot actions per state, 3 objectives, horizon 3,
    /// 2 successors per action pair; a state other than the start is terminal with
    /// probability 1/4; γ = 1 or drawn in `[0.5, 1)`.
    fn default() -> Self {
        Self { states: 4, actions: 3, objectives: 3, horizon: 3, successors: 2, terminal: 0.25, discounted: true }
    }
}

impl RandomGameConfig {
    /// At most this many states (≥ 1).
    pub fn with_states(self, n: usize) -> Self {
        Self { states: n.max(1), ..self }
    }

    /// At most this many human and robot actions per state (≥ 1).
    pub fn with_actions(self, n: usize) -> Self {
        Self { actions: n.max(1), ..self }
    }

    /// At most this many objectives (≥ 1).
    pub fn with_objectives(self, n: usize) -> Self {
        Self { objectives: n.max(1), ..self }
    }

    /// At most this many turns (≥ 1).
    pub fn with_horizon(self, n: usize) -> Self {
        Self { horizon: n.max(1), ..self }
    }

    /// At most this many next states per action pair (≥ 1): 1 makes every game
    /// deterministic.
    pub fn with_successors(self, n: usize) -> Self {
        Self { successors: n.max(1), ..self }
    }

    /// The probability that a state other than the start is terminal, clamped to `[0, 1]`.
    pub fn with_terminal_probability(self, p: f64) -> Self {
        Self { terminal: if p.is_nan() { 0.0 } else { p.clamp(0.0, 1.0) }, ..self }
    }

    /// Whether γ may be below 1 (drawn in `[0.5, 1)`); otherwise γ = 1.
    pub fn with_discounting(self, discounted: bool) -> Self {
        Self { discounted, ..self }
    }

    /// The most states.
    pub fn states(&self) -> usize {
        self.states
    }

    /// The most actions per state.
    pub fn actions(&self) -> usize {
        self.actions
    }

    /// The most objectives.
    pub fn objectives(&self) -> usize {
        self.objectives
    }

    /// The longest horizon.
    pub fn horizon(&self) -> usize {
        self.horizon
    }
}

/// One state's random tables, before the names are given.
#[derive(Debug, Clone)]
struct Draft {
    terminal: bool,
    nh: usize,
    nr: usize,
    /// `[r][h]`: (next state, weight).
    transitions: Vec<Vec<Vec<(usize, f64)>>>,
    /// `[r][h][θ]`.
    rewards: Vec<Vec<Vec<f64>>>,
}

fn draft(ns: usize, nt: usize, cfg: RandomGameConfig, start: bool) -> impl Strategy<Value = Draft> {
    let terminal = if start { Just(false).boxed() } else { prop::bool::weighted(cfg.terminal).boxed() };
    (terminal, 1..=cfg.actions, 1..=cfg.actions).prop_flat_map(move |(terminal, nh, nr)| {
        let pair = (
            prop::collection::vec((0..ns, 1u32..=4), 1..=cfg.successors),
            prop::collection::vec((-4i32..=4).prop_map(|x| f64::from(x) / 4.0), nt),
        );
        prop::collection::vec(prop::collection::vec(pair, nh), nr).prop_map(move |table| {
            let transitions = table
                .iter()
                .map(|row| row.iter().map(|(succ, _)| succ.iter().map(|&(s, w)| (s, f64::from(w))).collect()).collect())
                .collect();
            let rewards = table.iter().map(|row| row.iter().map(|(_, r)| r.clone()).collect()).collect();
            Draft { terminal, nh, nr, transitions, rewards }
        })
    })
}

/// Small random finite CIRL games of the given shape, as [`TabularGame`]s that compile
/// ([`CompiledGame::new`](crate::game::CompiledGame::new) accepts every one): state-dependent
/// action sets, stochastic transitions (repeated successors included), terminal states,
/// rewards in multiples of 1/4 in `[−1, 1]`, priors with exact zeros, a horizon, and γ = 1
/// or a discount below 1.
///
/// # Example
/// Every random game solves, and its exact forward evaluation agrees with the solver:
/// ```
/// use cirl::prelude::*;
/// use cirl::proptest::prelude::*;
/// use cirl::testing::{RandomGameConfig, random_game};
/// let mut runner = cirl::proptest::test_runner::TestRunner::deterministic();
/// let games = random_game(&RandomGameConfig::default().with_horizon(2));
/// runner.run(&games, |g| {
///     let game = CompiledGame::new(&g).unwrap();
///     let sol = ExactSolver::new(HumanModel::pedagogic(Boltzmann::new(2.0).unwrap())).solve(&game, Run::default()).unwrap();
///     let ev = evaluate(&game, &sol).unwrap();
///     prop_assert!((ev.expected - sol.expected_value()).abs() < 1e-9);
///     Ok(())
/// }).unwrap();
/// ```
pub fn random_game(config: &RandomGameConfig) -> impl Strategy<Value = TabularGame> + use<> {
    let cfg = *config;
    (1..=cfg.states, 1..=cfg.objectives, 1..=cfg.horizon).prop_flat_map(move |(ns, nt, horizon)| {
        let states = (draft(ns, nt, cfg, true), prop::collection::vec(draft(ns, nt, cfg, false), ns - 1));
        let prior = prop::collection::vec(prop_oneof![1 => Just(0.0), 3 => (1u32..=8).prop_map(f64::from)], nt);
        let discount = if cfg.discounted { prop_oneof![Just(1.0), 0.5f64..1.0].boxed() } else { Just(1.0).boxed() };
        (states, prior, discount).prop_filter_map("a well-formed game", move |((first, rest), weights, gamma)| {
            let drafts: Vec<Draft> = std::iter::once(first).chain(rest).collect();
            build(&drafts, nt, &weights, gamma, horizon).ok()
        })
    })
}

/// Names the drafts' states, actions and objectives and normalises their weights.
fn build(drafts: &[Draft], nt: usize, weights: &[f64], gamma: f64, horizon: usize) -> crate::Result<TabularGame> {
    let objectives: Vec<String> = (0..nt).map(|k| format!("o{k}")).collect();
    let states: Vec<TabularState> = drafts
        .iter()
        .enumerate()
        .map(|(i, d)| {
            let name = format!("s{i}");
            if d.terminal {
                return TabularState::terminal(name);
            }
            let transitions: Vec<Vec<Vec<(usize, f64)>>> = d
                .transitions
                .iter()
                .map(|row| {
                    row.iter()
                        .map(|succ| {
                            let z: f64 = succ.iter().map(|(_, w)| w).sum();
                            succ.iter().map(|&(s, w)| (s, w / z)).collect()
                        })
                        .collect()
                })
                .collect();
            TabularState {
                name,
                terminal: false,
                human_actions: (0..d.nh).map(|h| format!("h{h}")).collect(),
                robot_actions: (0..d.nr).map(|r| format!("r{r}")).collect(),
                // The drafts are drawn `[a_R][a_H]`, as 0.2 drew them, so that a seed gives
                // the same games; a `TabularState` is `[a_H][a_R]`.
                transitions: transpose(transitions),
                rewards: transpose(d.rewards.clone()),
            }
        })
        .collect();
    let total: f64 = weights.iter().sum();
    let prior: Vec<f64> = if total > 0.0 {
        weights.iter().map(|w| w / total).collect()
    } else {
        // No weight at all: the point mass on the first objective.
        (0..nt).map(|k| f64::from(u8::from(k == 0))).collect()
    };
    TabularGame::new(objectives, states, 0, prior, gamma, Some(horizon))
}
