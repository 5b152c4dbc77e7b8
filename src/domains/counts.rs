//! Count ChefWorld: the encoding behind the paper's Table 1.

use std::fmt;

use crate::error::{Error, Result, check_len, check_param};
use crate::game::CirlGame;
use crate::prob;

/// The reward for every objective on entering the ruined state.
pub const RUIN_REWARD: f64 = -100.0;

/// A state of count ChefWorld: the count of every ingredient, or ruined.
///
/// # Example
/// ```
/// use cirl::domains::CountState;
/// assert_eq!(CountState::Counts(vec![0, 2, 1]).to_string(), "0,2,1");
/// assert_eq!(CountState::Ruined.to_string(), "ruined");
/// ```
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum CountState {
    /// The counts, each in `0..=cap`.
    Counts(Vec<u8>),
    /// Some count went above the cap: absorbing and terminal.
    Ruined,
}

impl fmt::Display for CountState {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if let CountState::Counts(c) = self { f.write_str(&join(c)) } else { f.write_str("ruined") }
    }
}

/// An action of either agent: wait, or add one unit of an ingredient.
///
/// # Example
/// ```
/// assert_eq!(cirl::domains::CountAction::Add(1).to_string(), "add 1");
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum CountAction {
    /// Do nothing.
    Wait,
    /// Add one unit of ingredient `i`.
    Add(usize),
}

impl fmt::Display for CountAction {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CountAction::Wait => f.write_str("wait"),
            CountAction::Add(i) => write!(f, "add {i}"),
        }
    }
}

fn join(c: &[u8]) -> String {
    c.iter().map(u8::to_string).collect::<Vec<_>>().join(",")
}

/// Count ChefWorld, the encoding behind Table 1 (`docs/semantics.md`, section 7).
///
/// - n ingredients, each a count in `0..=cap`; start all zero.
/// - Both agents: wait, add one unit of ingredient 0, …, n−1 (in that order).
/// - `s' = s + a_R + a_H`; any count above the cap moves to the absorbing terminal state
///   ruined, with reward [`RUIN_REWARD`] for every θ on entering it.
/// - `r = 1` on entering the intended recipe's counts; γ = 1 unless set.
///
/// Objectives are the recipes' count vectors, named by their counts joined with commas.
///
/// # Example
/// ```
/// use cirl::prelude::*;
/// let w = CountChefWorld::new(2, 1, vec![vec![1, 0], vec![0, 1]], 1)?;
/// let sol = ExactSolver::new(HumanModel::pedagogic(Rational)).solve(&CompiledGame::new(&w)?, Run::default())?;
/// assert!((sol.expected_value() - 1.0).abs() < 1e-12); // the human adds her ingredient
/// # Ok::<(), cirl::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct CountChefWorld {
    ingredients: usize,
    cap: u8,
    recipes: Vec<Vec<u8>>,
    horizon: Option<usize>,
    discount: f64,
    prior: Vec<f64>,
}

impl CountChefWorld {
    /// `ingredients` ingredients capped at `cap`, the given recipes, `horizon` turns,
    /// γ = 1 and a uniform prior.
    ///
    /// # Errors
    /// [`Error::EmptySet`] for no ingredients or no recipes; [`Error::LengthMismatch`] for
    /// a recipe of the wrong length; [`Error::OutsideStateSpace`] for a count above the
    /// cap; [`Error::DuplicateLabel`] for
    /// a repeated recipe; [`Error::InvalidParameter`] for a horizon of 0.
    ///
    /// # Example
    /// ```
    /// use cirl::domains::CountChefWorld;
    /// assert!(CountChefWorld::new(2, 1, vec![vec![1, 1]], 2).is_ok());
    /// assert!(CountChefWorld::new(2, 1, vec![vec![2, 1]], 2).is_err()); // count above the cap
    /// ```
    pub fn new(ingredients: usize, cap: u8, recipes: Vec<Vec<u8>>, horizon: usize) -> Result<Self> {
        if ingredients == 0 {
            return Err(Error::EmptySet { what: "ingredients", context: None });
        }
        if recipes.is_empty() {
            return Err(Error::EmptySet { what: "recipes", context: None });
        }
        for (i, r) in recipes.iter().enumerate() {
            check_len("recipe", ingredients, r.len())?;
            if let Some((ingredient, &c)) = r.iter().enumerate().find(|&(_, &c)| c > cap) {
                let detail = format!("count {c} of ingredient {ingredient} is above the cap {cap}");
                return Err(Error::OutsideStateSpace { what: "recipe", label: join(r), detail });
            }
            if recipes[..i].contains(r) {
                return Err(Error::DuplicateLabel { what: "recipe", label: join(r) });
            }
        }
        prob::check_discount_horizon(1.0, Some(horizon))?;
        let n = recipes.len();
        Ok(Self { ingredients, cap, recipes, horizon: Some(horizon), discount: 1.0, prior: vec![1.0 / n as f64; n] })
    }

    /// The Table 1 configuration: 3 ingredients, cap 2, recipes (0,2,1), (1,0,2),
    /// (2,1,1), (2,0,2), horizon 2, uniform prior.
    pub fn table1() -> Self {
        Self::new(3, 2, vec![vec![0, 2, 1], vec![1, 0, 2], vec![2, 1, 1], vec![2, 0, 2]], 2)
            .expect("the Table 1 configuration is valid")
    }

    /// The scaling family of the benchmarks (docs/performance.md): `ingredients` ∈ 3..=5
    /// and `objectives` ∈ 1..=6 recipes from a fixed list, cap 2, uniform prior, γ = 1.
    ///
    /// - 3 ingredients, horizon 2: (0,2,1) (1,0,2) (2,1,1) (2,0,2) (1,2,0) (0,1,2), Table 1's
    ///   four first;
    /// - 4 ingredients, horizon 2: (2,0,2,0) (0,2,0,2) (2,2,0,0) (0,0,2,2) (2,0,0,2) (0,2,2,0);
    /// - 5 ingredients, horizon 3: (2,0,2,0,2) (0,0,2,0,2) (0,0,2,2,0) (0,2,2,0,0) (2,0,2,0,0)
    ///   (0,0,2,2,2), the issue's six.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] outside those ranges.
    ///
    /// # Example
    /// ```
    /// use cirl::domains::CountChefWorld;
    /// let w = CountChefWorld::scaling(3, 4).unwrap();
    /// assert_eq!(w, CountChefWorld::table1());
    /// assert!(CountChefWorld::scaling(6, 2).is_err());
    /// ```
    pub fn scaling(ingredients: usize, objectives: usize) -> Result<Self> {
        let expected = "3, 4 or 5 ingredients in the scaling family";
        let (list, horizon): (&[&[u8]], usize) = match ingredients {
            3 => (&[&[0, 2, 1], &[1, 0, 2], &[2, 1, 1], &[2, 0, 2], &[1, 2, 0], &[0, 1, 2]], 2),
            4 => (&[&[2, 0, 2, 0], &[0, 2, 0, 2], &[2, 2, 0, 0], &[0, 0, 2, 2], &[2, 0, 0, 2], &[0, 2, 2, 0]], 2),
            5 => (
                &[
                    &[2, 0, 2, 0, 2],
                    &[0, 0, 2, 0, 2],
                    &[0, 0, 2, 2, 0],
                    &[0, 2, 2, 0, 0],
                    &[2, 0, 2, 0, 0],
                    &[0, 0, 2, 2, 2],
                ],
                3,
            ),
            _ => return Err(Error::InvalidParameter { name: "ingredients", value: ingredients as f64, expected }),
        };
        let expected = "1 to 6 objectives in the scaling family";
        check_param((1..=list.len()).contains(&objectives), "objectives", objectives as f64, expected)?;
        Self::new(ingredients, 2, list[..objectives].iter().map(|r| r.to_vec()).collect(), horizon)
    }

    /// The same world with discount γ and horizon (`None`: infinite, needs γ < 1).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for γ ∉ [0, 1] or a horizon of 0;
    /// [`Error::MissingHorizon`] for γ = 1 without a horizon.
    ///
    /// # Example
    /// ```
    /// use cirl::domains::CountChefWorld;
    /// assert!(CountChefWorld::table1().with_discount(0.95, None).is_ok());
    /// assert!(CountChefWorld::table1().with_discount(1.0, None).is_err());
    /// ```
    pub fn with_discount(mut self, discount: f64, horizon: Option<usize>) -> Result<Self> {
        prob::check_discount_horizon(discount, horizon)?;
        self.discount = discount;
        self.horizon = horizon;
        Ok(self)
    }

    /// The same world with another prior (one entry per recipe).
    ///
    /// # Errors
    /// [`Error::LengthMismatch`] and the distribution errors of a bad prior.
    ///
    /// # Example
    /// ```
    /// assert!(cirl::domains::CountChefWorld::table1().with_prior(vec![0.4, 0.2, 0.2, 0.2]).is_ok());
    /// ```
    pub fn with_prior(self, prior: Vec<f64>) -> Result<Self> {
        prob::check_prior(&prior, self.recipes.len())?;
        Ok(Self { prior, ..self })
    }

    /// The recipes, in objective order.
    pub fn recipes(&self) -> &[Vec<u8>] {
        &self.recipes
    }

    /// A recipe's name: its counts joined with commas.
    ///
    /// # Example
    /// ```
    /// assert_eq!(cirl::domains::CountChefWorld::recipe_name(&[2, 0, 2]), "2,0,2");
    /// ```
    pub fn recipe_name(recipe: &[u8]) -> String {
        join(recipe)
    }

    fn actions(&self) -> Vec<CountAction> {
        std::iter::once(CountAction::Wait).chain((0..self.ingredients).map(CountAction::Add)).collect()
    }

    fn step(&self, s: &CountState, h: CountAction, r: CountAction) -> CountState {
        let CountState::Counts(c) = s else { return CountState::Ruined };
        let mut next: Vec<u16> = c.iter().map(|&x| u16::from(x)).collect();
        for a in [r, h] {
            if let CountAction::Add(i) = a {
                next[i] += 1;
            }
        }
        if next.iter().any(|&x| x > u16::from(self.cap)) {
            CountState::Ruined
        } else {
            CountState::Counts(next.into_iter().map(|x| x as u8).collect())
        }
    }
}

impl CirlGame for CountChefWorld {
    type State = CountState;
    type HumanAction = CountAction;
    type RobotAction = CountAction;
    type Objective = Vec<u8>;
    type Reward = f64;

    fn initial_state(&self) -> CountState {
        CountState::Counts(vec![0; self.ingredients])
    }
    fn objectives(&self) -> Vec<Vec<u8>> {
        self.recipes.clone()
    }
    fn prior(&self) -> Vec<f64> {
        self.prior.clone()
    }
    fn human_actions(&self, _: &CountState) -> Vec<CountAction> {
        self.actions()
    }
    fn robot_actions(&self, _: &CountState) -> Vec<CountAction> {
        self.actions()
    }
    fn transition(&self, s: &CountState, h: &CountAction, r: &CountAction) -> Vec<(CountState, f64)> {
        vec![(self.step(s, *h, *r), 1.0)]
    }
    fn reward(&self, s: &CountState, h: &CountAction, r: &CountAction, theta: &Vec<u8>) -> f64 {
        match (s, self.step(s, *h, *r)) {
            (CountState::Ruined, _) => 0.0,
            (_, CountState::Ruined) => RUIN_REWARD,
            (CountState::Counts(c), CountState::Counts(n)) => f64::from(c != theta && &n == theta),
        }
    }
    fn is_terminal(&self, s: &CountState) -> bool {
        *s == CountState::Ruined
    }
    fn discount(&self) -> f64 {
        self.discount
    }
    fn horizon(&self) -> Option<usize> {
        self.horizon
    }
}

#[cfg(test)]
#[allow(clippy::float_cmp)] // exact values: 0/1 rewards, point masses, dyadic sums
mod tests {
    use super::*;
    use crate::game::{CompiledGame, Views};

    #[test]
    fn overflow_ruins() {
        let w = CountChefWorld::table1();
        let s = CountState::Counts(vec![2, 0, 0]);
        assert_eq!(w.step(&s, CountAction::Add(0), CountAction::Wait), CountState::Ruined);
        assert_eq!(w.reward(&s, &CountAction::Add(0), &CountAction::Wait, &vec![0, 2, 1]), RUIN_REWARD);
        let s = CountState::Counts(vec![1, 0, 2]);
        assert_eq!(w.step(&s, CountAction::Add(0), CountAction::Add(0)), CountState::Ruined);
    }

    #[test]
    fn reward_on_entering_the_recipe() {
        let w = CountChefWorld::table1();
        let s = CountState::Counts(vec![0, 1, 1]);
        let theta = vec![0, 2, 1];
        assert_eq!(w.reward(&s, &CountAction::Add(1), &CountAction::Wait, &theta), 1.0);
        assert_eq!(w.reward(&s, &CountAction::Wait, &CountAction::Add(1), &theta), 1.0);
        assert_eq!(w.reward(&s, &CountAction::Wait, &CountAction::Wait, &theta), 0.0);
        let at = CountState::Counts(theta.clone());
        assert_eq!(w.reward(&at, &CountAction::Wait, &CountAction::Wait, &theta), 0.0);
    }

    #[test]
    fn table1_state_space() {
        let g = CompiledGame::new(&CountChefWorld::table1()).unwrap();
        // Every count vector in {0,1,2}^3 is reachable (the search ignores the horizon),
        // plus ruined.
        assert_eq!(g.tables().num_states(), 27 + 1);
        let ruined = g.state_id(&CountState::Ruined).unwrap();
        assert!(g.tables().is_terminal(ruined).unwrap());
        assert_eq!(g.tables().num_robot_actions(ruined), Ok(0));
    }

    #[test]
    fn bad_configurations_are_errors() {
        assert!(matches!(CountChefWorld::new(0, 2, vec![vec![]], 2), Err(Error::EmptySet { .. })));
        assert!(matches!(CountChefWorld::new(2, 2, vec![], 2), Err(Error::EmptySet { .. })));
        assert!(matches!(CountChefWorld::new(2, 2, vec![vec![1]], 2), Err(Error::LengthMismatch { .. })));
        assert!(matches!(
            CountChefWorld::new(2, 2, vec![vec![3, 0]], 2),
            Err(Error::OutsideStateSpace { what: "recipe", .. })
        ));
        assert!(matches!(
            CountChefWorld::new(2, 2, vec![vec![1, 0], vec![1, 0]], 2),
            Err(Error::DuplicateLabel { .. })
        ));
        assert!(matches!(CountChefWorld::new(2, 2, vec![vec![1, 0]], 0), Err(Error::InvalidParameter { .. })));
        let w = CountChefWorld::table1();
        assert!(matches!(w.clone().with_discount(1.0, None), Err(Error::MissingHorizon { .. })));
        assert!(matches!(
            w.clone().with_discount(-0.1, Some(2)),
            Err(Error::InvalidParameter { name: "discount", .. })
        ));
        assert!(w.with_discount(0.95, None).is_ok());
    }
}
