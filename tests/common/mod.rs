//! Test games shared by the integration tests.
#![allow(dead_code)]

use cirl::game::CirlGame;

/// A small configurable game whose every table can be made invalid, for the error tests,
/// and whose transitions are stochastic, for the solver tests.
///
/// States 0..=3: from 0 both agents choose 0 or 1; the pair leads to state 1 or 2 with
/// probabilities depending on the actions; state 3 is terminal. Objective k likes the
/// human choosing k at state 0 and the robot choosing k at states 1 and 2.
#[derive(Debug, Clone)]
pub struct Toy {
    pub objectives: usize,
    pub prior: Vec<f64>,
    pub discount: f64,
    pub horizon: Option<usize>,
    pub human_actions: usize,
    pub robot_actions: usize,
    pub probs: Vec<f64>,
    pub reward_override: Option<f64>,
    pub empty_support: bool,
    pub duplicate_objective: bool,
    pub endless: bool,
}

impl Default for Toy {
    fn default() -> Self {
        Self {
            objectives: 2,
            prior: vec![0.5, 0.5],
            discount: 1.0,
            horizon: Some(3),
            human_actions: 2,
            robot_actions: 2,
            probs: vec![0.7, 0.3],
            reward_override: None,
            empty_support: false,
            duplicate_objective: false,
            endless: false,
        }
    }
}

impl CirlGame for Toy {
    type State = u32;
    type HumanAction = usize;
    type RobotAction = usize;
    type Objective = usize;
    type Reward = f64;

    fn initial_state(&self) -> u32 {
        0
    }
    fn objectives(&self) -> Vec<usize> {
        if self.duplicate_objective { vec![0, 0] } else { (0..self.objectives).collect() }
    }
    fn prior(&self) -> Vec<f64> {
        self.prior.clone()
    }
    fn human_actions(&self, _: &u32) -> Vec<usize> {
        (0..self.human_actions).collect()
    }
    fn robot_actions(&self, _: &u32) -> Vec<usize> {
        (0..self.robot_actions).collect()
    }
    fn transition(&self, s: &u32, h: &usize, r: &usize) -> Vec<(u32, f64)> {
        if self.empty_support {
            return vec![];
        }
        if self.endless {
            return vec![(s + 1, 1.0)];
        }
        match s {
            0 => {
                let (a, b) = if (h + r).is_multiple_of(2) {
                    (self.probs[0], self.probs[1])
                } else {
                    (self.probs[1], self.probs[0])
                };
                vec![(1, a), (2, b)]
            }
            1 if *h == 1 => vec![(3, 1.0)],
            _ => vec![(0, 0.5), (1, 0.25), (1, 0.25)],
        }
    }
    fn reward(&self, s: &u32, h: &usize, r: &usize, theta: &usize) -> f64 {
        if let Some(v) = self.reward_override {
            return v;
        }
        match s {
            0 => f64::from(u8::from(h == theta)) * 0.3,
            1 => f64::from(u8::from(r == theta)),
            _ => f64::from(u8::from(r == theta)) * 0.5 - 0.1 * (*h as f64),
        }
    }
    fn is_terminal(&self, s: &u32) -> bool {
        *s == 3 && !self.endless
    }
    fn discount(&self) -> f64 {
        self.discount
    }
    fn horizon(&self) -> Option<usize> {
        self.horizon
    }
}

use std::sync::Arc;

use cirl::game::{CompiledGame, Tables};
use cirl::human::{Boltzmann, ChoiceRule, HumanKind, HumanModel, Rational};

/// The β of the paper's Table 1 columns (∞: the rational human).
pub const BETAS: [f64; 4] = [1.0, 2.5, 5.0, f64::INFINITY];

/// The choice rule of rationality β: Boltzmann, or Rational for β = ∞.
pub fn rule(beta: f64) -> Arc<dyn ChoiceRule> {
    if beta.is_infinite() { Arc::new(Rational) } else { Arc::new(Boltzmann::new(beta).unwrap()) }
}

/// The pedagogic human of rationality β.
pub fn pedagogic(beta: f64) -> HumanModel {
    HumanModel::new(HumanKind::Pedagogic, rule(beta))
}

/// The literal human of rationality β.
pub fn literal(beta: f64) -> HumanModel {
    HumanModel::new(HumanKind::Literal, rule(beta))
}

/// The human of `kind` with rationality β.
pub fn human(kind: HumanKind, beta: f64) -> HumanModel {
    HumanModel::new(kind, rule(beta))
}

/// A game's shared tables.
pub fn tables<G: CirlGame>(game: &G) -> Arc<Tables> {
    Arc::clone(CompiledGame::new(game).unwrap().tables())
}

/// Everything a search reports, in bits (as text, to compare): the action, the root's
/// statistics, the tree's size, the values by objective and the simulated human's
/// frequencies at the chosen action. No state ids: searches on games whose states are
/// numbered differently compare too.
pub fn search_bits(s: &cirl::solver::Search) -> String {
    format!(
        "{:?}",
        (
            s.robot_action.index(),
            s.value.to_bits(),
            s.std_error.map(f64::to_bits),
            s.actions.iter().map(|a| (a.visits, a.mean.map(f64::to_bits))).collect::<Vec<_>>(),
            s.tree_nodes,
            s.values_by_objective().iter().map(|v| v.map(f64::to_bits)).collect::<Vec<_>>(),
            s.human_frequencies().iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
        )
    )
}

/// `quick` cases in a plain run of the test suite, `full` with `CIRL_FULL_TESTS=1` (CI sets
/// it): the fuzz and statistics runs' sizes.
#[allow(dead_code)] // not every test binary fuzzes
pub fn cases(quick: u32, full: u32) -> u32 {
    if std::env::var_os("CIRL_FULL_TESTS").is_some() { full } else { quick }
}
