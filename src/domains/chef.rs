//! ChefWorld as the paper's text describes it (§3).

use std::fmt;

use crate::error::{Error, Result};
use crate::game::CirlGame;
use crate::prob;

/// Spinach: absent or chopped.
#[allow(missing_docs)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Spinach {
    Absent,
    Chopped,
}

/// Tomatoes: absent, chopped or puréed.
#[allow(missing_docs)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Tomatoes {
    Absent,
    Chopped,
    Pureed,
}

/// Bread: absent, sliced or toasted.
#[allow(missing_docs)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Bread {
    Absent,
    Sliced,
    Toasted,
}

/// A state of the kitchen.
///
/// # Example
/// ```
/// use cirl::domains::Kitchen;
/// assert_eq!(Kitchen::EMPTY.to_string(), "spinach absent, tomatoes absent, bread absent");
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Kitchen {
    /// The spinach.
    pub spinach: Spinach,
    /// The tomatoes.
    pub tomatoes: Tomatoes,
    /// The bread.
    pub bread: Bread,
}

impl Kitchen {
    /// The start state: everything absent.
    pub const EMPTY: Kitchen = Kitchen { spinach: Spinach::Absent, tomatoes: Tomatoes::Absent, bread: Bread::Absent };

    /// Applies one action (of either agent): chop/slice take absent → chopped/sliced,
    /// purée takes chopped → puréed, toast takes sliced → toasted; an action that does not
    /// apply is a no-op.
    fn apply(mut self, a: ChefRobotAction) -> Self {
        use ChefRobotAction as A;
        match a {
            A::Wait => {}
            A::ChopSpinach if self.spinach == Spinach::Absent => self.spinach = Spinach::Chopped,
            A::ChopTomatoes if self.tomatoes == Tomatoes::Absent => self.tomatoes = Tomatoes::Chopped,
            A::SliceBread if self.bread == Bread::Absent => self.bread = Bread::Sliced,
            A::PureeTomatoes if self.tomatoes == Tomatoes::Chopped => self.tomatoes = Tomatoes::Pureed,
            A::ToastBread if self.bread == Bread::Sliced => self.bread = Bread::Toasted,
            _ => {}
        }
        self
    }
}

impl fmt::Display for Kitchen {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        // Each ingredient's state is its variant's name in lower case.
        let word = |x: &dyn fmt::Debug| format!("{x:?}").to_lowercase();
        write!(f, "spinach {}, tomatoes {}, bread {}", word(&self.spinach), word(&self.tomatoes), word(&self.bread))
    }
}

/// The human's actions, in the game's order.
#[allow(missing_docs)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum ChefHumanAction {
    Wait,
    ChopSpinach,
    ChopTomatoes,
    SliceBread,
}

impl ChefHumanAction {
    /// All human actions in order.
    pub const ALL: [ChefHumanAction; 4] = [Self::Wait, Self::ChopSpinach, Self::ChopTomatoes, Self::SliceBread];

    fn as_robot(self) -> ChefRobotAction {
        // The human's actions are the robot's first four, in the same order.
        ChefRobotAction::ALL[self as usize]
    }
}

/// The robot's actions, in the game's order; only the robot can purée and toast.
#[allow(missing_docs)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum ChefRobotAction {
    Wait,
    ChopSpinach,
    ChopTomatoes,
    SliceBread,
    PureeTomatoes,
    ToastBread,
}

impl ChefRobotAction {
    /// All robot actions in order.
    pub const ALL: [ChefRobotAction; 6] =
        [Self::Wait, Self::ChopSpinach, Self::ChopTomatoes, Self::SliceBread, Self::PureeTomatoes, Self::ToastBread];
}

/// A recipe (an objective θ): a named target kitchen state.
///
/// # Example
/// ```
/// use cirl::domains::Recipe;
/// assert_eq!(Recipe::parse("soup").unwrap(), Recipe::soup());
/// let r = Recipe::parse("bruschetta:absent/chopped/toasted").unwrap();
/// assert_eq!(r.name(), "bruschetta");
/// assert!(Recipe::parse("odd:pureed/chopped/toasted").is_err()); // spinach cannot be puréed
/// ```
#[derive(Debug, Clone, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Recipe {
    name: String,
    target: Kitchen,
}

impl Recipe {
    /// A recipe named `name` with target state `target`.
    ///
    /// # Example
    /// ```
    /// use cirl::domains::{Kitchen, Recipe};
    /// let r = Recipe::new("toast", Kitchen { bread: cirl::domains::Bread::Toasted, ..Kitchen::EMPTY });
    /// assert_eq!(r.name(), "toast");
    /// ```
    pub fn new(name: impl Into<String>, target: Kitchen) -> Self {
        Self { name: name.into(), target }
    }
    /// Soup: spinach absent, tomatoes puréed, bread toasted.
    ///
    /// # Example
    /// ```
    /// assert_eq!(cirl::domains::Recipe::soup().target().tomatoes, cirl::domains::Tomatoes::Pureed);
    /// ```
    pub fn soup() -> Self {
        Self::new("soup", Kitchen { spinach: Spinach::Absent, tomatoes: Tomatoes::Pureed, bread: Bread::Toasted })
    }
    /// Salad: spinach chopped, tomatoes chopped, bread toasted.
    pub fn salad() -> Self {
        Self::new("salad", Kitchen { spinach: Spinach::Chopped, tomatoes: Tomatoes::Chopped, bread: Bread::Toasted })
    }
    /// Parses `soup`, `salad`, or `name:SPINACH/TOMATOES/BREAD` with the ingredient
    /// states' words (`absent`/`chopped`; `absent`/`chopped`/`pureed`;
    /// `absent`/`sliced`/`toasted`).
    ///
    /// # Errors
    /// [`Error::Unknown`] for an unknown name or a malformed entry;
    /// [`Error::OutsideStateSpace`] for an ingredient state that does not exist (spinach
    /// cannot be puréed, bread cannot be chopped, …).
    ///
    /// # Example
    /// ```
    /// assert_eq!(cirl::domains::Recipe::parse("salad").unwrap().name(), "salad");
    /// ```
    pub fn parse(text: &str) -> Result<Self> {
        let unknown = |label: &str| Error::Unknown { what: "recipe", label: label.to_string() };
        match text {
            "soup" => return Ok(Self::soup()),
            "salad" => return Ok(Self::salad()),
            _ => {}
        }
        let (name, spec) = text.split_once(':').ok_or_else(|| unknown(text))?;
        let parts: Vec<&str> = spec.split('/').map(str::trim).collect();
        let [sp, to, br] = parts.as_slice() else { return Err(unknown(text)) };
        let outside = |ingredient: &str, word: &str, valid: &str| Error::OutsideStateSpace {
            what: "recipe",
            label: text.to_string(),
            detail: format!("{ingredient} cannot be {word:?} (it is one of {valid})"),
        };
        let spinach = match *sp {
            "absent" => Spinach::Absent,
            "chopped" => Spinach::Chopped,
            w => return Err(outside("spinach", w, "absent, chopped")),
        };
        let tomatoes = match *to {
            "absent" => Tomatoes::Absent,
            "chopped" => Tomatoes::Chopped,
            "pureed" => Tomatoes::Pureed,
            w => return Err(outside("tomatoes", w, "absent, chopped, pureed")),
        };
        let bread = match *br {
            "absent" => Bread::Absent,
            "sliced" => Bread::Sliced,
            "toasted" => Bread::Toasted,
            w => return Err(outside("bread", w, "absent, sliced, toasted")),
        };
        if name.is_empty() || name.contains(char::is_whitespace) {
            return Err(unknown(text));
        }
        Ok(Self::new(name, Kitchen { spinach, tomatoes, bread }))
    }
    /// The recipe's name.
    pub fn name(&self) -> &str {
        &self.name
    }
    /// The target state.
    pub fn target(&self) -> Kitchen {
        self.target
    }
}

/// ChefWorld as the paper's text describes it (§3; `docs/semantics.md`, section 7).
///
/// - State: a [`Kitchen`]; start all absent.
/// - Human actions: wait, chop spinach, chop tomatoes, slice bread. Robot actions: the
///   same plus purée tomatoes and toast bread.
/// - A turn applies the robot's action, then the human's to the result.
/// - `r(s, a_H, a_R; θ) = 1` if `s ≠ target(θ)` and `s' = target(θ)`, else 0; γ = 1
///   unless set by [`with_discount`](Self::with_discount).
///
/// # Example
/// ```
/// use cirl::prelude::*;
/// let game = CompiledGame::new(&ChefWorld::paper().with_horizon(3)?)?;
/// let sol = ExactSolver::new(HumanModel::pedagogic(Rational)).solve(&game, Run::default())?;
/// // Salad takes two turns, soup three: the rational team makes both.
/// assert!((sol.expected_value() - 1.0).abs() < 1e-12);
/// # Ok::<(), cirl::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct ChefWorld {
    recipes: Vec<Recipe>,
    horizon: usize,
    prior: Vec<f64>,
    discount: f64,
}

impl ChefWorld {
    /// Soup and salad, horizon 4, uniform prior: the paper's Figure 1 setting (with the
    /// uniform prior; Figure 1 itself uses `with_prior(vec![0.2, 0.8])`).
    pub fn paper() -> Self {
        Self { recipes: vec![Recipe::soup(), Recipe::salad()], horizon: 4, prior: vec![0.5, 0.5], discount: 1.0 }
    }

    /// The given recipes, horizon 4 and a uniform prior.
    ///
    /// # Errors
    /// [`Error::EmptySet`] for no recipes; [`Error::DuplicateLabel`] for two recipes with
    /// the same name or target.
    ///
    /// # Example
    /// ```
    /// use cirl::domains::{ChefWorld, Recipe};
    /// assert!(ChefWorld::new(vec![Recipe::salad(), Recipe::soup()]).is_ok());
    /// assert!(ChefWorld::new(vec![]).is_err());
    /// ```
    pub fn new(recipes: Vec<Recipe>) -> Result<Self> {
        if recipes.is_empty() {
            return Err(Error::EmptySet { what: "recipes", context: None });
        }
        for (i, r) in recipes.iter().enumerate() {
            if recipes[..i].iter().any(|o| o.name == r.name || o.target == r.target) {
                return Err(Error::DuplicateLabel { what: "recipe", label: r.name.clone() });
            }
        }
        let n = recipes.len();
        Ok(Self { recipes, horizon: 4, prior: vec![1.0 / n as f64; n], discount: 1.0 })
    }

    /// The same world with another horizon.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a horizon of 0.
    ///
    /// # Example
    /// ```
    /// assert!(cirl::domains::ChefWorld::paper().with_horizon(0).is_err());
    /// ```
    pub fn with_horizon(self, horizon: usize) -> Result<Self> {
        prob::check_discount_horizon(1.0, Some(horizon))?;
        Ok(Self { horizon, ..self })
    }

    /// The same world with discount γ (the paper's is 1).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for γ ∉ [0, 1].
    ///
    /// # Example
    /// ```
    /// assert!(cirl::domains::ChefWorld::paper().with_discount(0.9).is_ok());
    /// assert!(cirl::domains::ChefWorld::paper().with_discount(1.1).is_err());
    /// ```
    pub fn with_discount(self, discount: f64) -> Result<Self> {
        prob::check_discount_horizon(discount, Some(self.horizon))?;
        Ok(Self { discount, ..self })
    }

    /// The same world with another prior (one entry per recipe).
    ///
    /// # Errors
    /// [`Error::LengthMismatch`] and the distribution errors of a bad prior.
    ///
    /// # Example
    /// ```
    /// assert!(cirl::domains::ChefWorld::paper().with_prior(vec![0.2, 0.8]).is_ok());
    /// assert!(cirl::domains::ChefWorld::paper().with_prior(vec![0.2, 0.2]).is_err());
    /// ```
    pub fn with_prior(self, prior: Vec<f64>) -> Result<Self> {
        prob::check_prior(&prior, self.recipes.len())?;
        Ok(Self { prior, ..self })
    }

    /// The recipes, in objective order.
    pub fn recipes(&self) -> &[Recipe] {
        &self.recipes
    }
}

impl CirlGame for ChefWorld {
    type State = Kitchen;
    type HumanAction = ChefHumanAction;
    type RobotAction = ChefRobotAction;
    type Objective = Recipe;
    type Reward = f64;

    fn initial_state(&self) -> Kitchen {
        Kitchen::EMPTY
    }
    fn objectives(&self) -> Vec<Recipe> {
        self.recipes.clone()
    }
    fn prior(&self) -> Vec<f64> {
        self.prior.clone()
    }
    fn human_actions(&self, _: &Kitchen) -> Vec<ChefHumanAction> {
        ChefHumanAction::ALL.to_vec()
    }
    fn robot_actions(&self, _: &Kitchen) -> Vec<ChefRobotAction> {
        ChefRobotAction::ALL.to_vec()
    }
    fn transition(&self, s: &Kitchen, h: &ChefHumanAction, r: &ChefRobotAction) -> Vec<(Kitchen, f64)> {
        vec![(s.apply(*r).apply(h.as_robot()), 1.0)]
    }
    fn reward(&self, s: &Kitchen, h: &ChefHumanAction, r: &ChefRobotAction, theta: &Recipe) -> f64 {
        let next = s.apply(*r).apply(h.as_robot());
        f64::from(*s != theta.target && next == theta.target)
    }
    fn discount(&self) -> f64 {
        self.discount
    }
    fn horizon(&self) -> Option<usize> {
        Some(self.horizon)
    }
}

#[cfg(test)]
#[allow(clippy::float_cmp)] // exact values: 0/1 rewards, point masses, dyadic sums
mod tests {
    use super::*;
    use crate::game::CompiledGame;

    #[test]
    fn dynamics_follow_the_text() {
        use ChefRobotAction as R;
        let k = Kitchen::EMPTY.apply(R::PureeTomatoes);
        assert_eq!(k, Kitchen::EMPTY, "purée needs chopped tomatoes");
        let k = Kitchen::EMPTY.apply(R::ChopTomatoes).apply(R::PureeTomatoes);
        assert_eq!(k.tomatoes, Tomatoes::Pureed);
        let k = Kitchen::EMPTY.apply(R::ToastBread).apply(R::SliceBread).apply(R::ToastBread);
        assert_eq!(k.bread, Bread::Toasted);
        // Robot first, then human: the human's chop applies to the robot's result.
        let w = ChefWorld::paper();
        let next = w.transition(&Kitchen::EMPTY, &ChefHumanAction::ChopTomatoes, &R::PureeTomatoes);
        assert_eq!(next[0].0.tomatoes, Tomatoes::Chopped);
    }

    #[test]
    fn all_eighteen_states_are_reachable() {
        let g = CompiledGame::new(&ChefWorld::paper()).unwrap();
        assert_eq!(g.tables().num_states(), 2 * 3 * 3);
    }

    #[test]
    fn reward_on_entering_the_target_only() {
        let w = ChefWorld::paper();
        let salad = Recipe::salad();
        let almost = Kitchen { spinach: Spinach::Absent, ..salad.target() };
        assert_eq!(w.reward(&almost, &ChefHumanAction::ChopSpinach, &ChefRobotAction::Wait, &salad), 1.0);
        assert_eq!(w.reward(&salad.target(), &ChefHumanAction::Wait, &ChefRobotAction::Wait, &salad), 0.0);
        assert_eq!(w.reward(&almost, &ChefHumanAction::ChopSpinach, &ChefRobotAction::Wait, &Recipe::soup()), 0.0);
    }

    #[test]
    fn bad_configurations_are_errors() {
        assert!(matches!(ChefWorld::new(vec![]), Err(Error::EmptySet { .. })));
        assert!(matches!(ChefWorld::new(vec![Recipe::soup(), Recipe::soup()]), Err(Error::DuplicateLabel { .. })));
        assert!(matches!(ChefWorld::paper().with_horizon(0), Err(Error::InvalidParameter { name: "horizon", .. })));
        assert!(matches!(ChefWorld::paper().with_prior(vec![1.0]), Err(Error::LengthMismatch { .. })));
        assert!(matches!(ChefWorld::paper().with_prior(vec![0.7, 0.7]), Err(Error::NotADistribution { .. })));
        assert!(matches!(Recipe::parse("pizza"), Err(Error::Unknown { .. })));
        assert!(matches!(Recipe::parse("x:chopped/chopped"), Err(Error::Unknown { .. })));
        assert!(matches!(Recipe::parse("x:pureed/chopped/toasted"), Err(Error::OutsideStateSpace { .. })));
    }
}
