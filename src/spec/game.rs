//! The built-in games as a typed spec: the paper's Table 1, both ChefWorld encodings, the
//! buttons game, the off-switch game and the assistance games of Shah et al., each with
//! the keys it takes (`docs/game-format.md`).
//!
//! A spec is data ([`BuiltIn`] is serde's, tagged by `name`); [`BuiltIn::compile`] builds
//! the game as a tabular game in the domain's own names. The values' text forms
//! ([`BuiltIn::set_text`]: comma-separated lists, `;` between count recipes) are the ones
//! the `cirl` tool's `NAME?key=value&…` arguments and the Python bindings' string
//! arguments use.

use serde::{Deserialize, Serialize};

use crate::domains::{
    Buttons, ChefWorld, CountChefWorld, MealChoice, OffSwitch, Recipe, RedBlue, Wardrobe, WormyApples,
};
use crate::game::{CirlGame, CompiledGame, Label, TabularGame};
use crate::human::LiteralHuman;
use crate::spec::SpecError;

/// A built-in game and its settings; a setting left `None` takes the game's default.
///
/// ```
/// use cirl::{game::Views, spec::BuiltIn};
/// let mut spec = BuiltIn::named("chefworld:counts")?;
/// spec.set_text("recipes", "0,2,1;1,0,2")?;
/// assert_eq!(spec, BuiltIn::Counts { recipes: Some(vec![vec![0, 2, 1], vec![1, 0, 2]]), cap: None, horizon: None, prior: None, discount: None });
/// assert_eq!(spec.compile()?.objectives().len(), 2);
/// # Ok::<(), cirl::spec::SpecError>(())
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "name", deny_unknown_fields)]
pub enum BuiltIn {
    /// `table1`: the paper's Table 1 game ([`CountChefWorld::table1`]).
    #[serde(rename = "table1")]
    Table1 {
        /// The prior over the four recipes (default uniform).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        prior: Option<Vec<f64>>,
    },
    /// `chefworld:seed` (alias `chefworld`): the ingredient-by-ingredient ChefWorld
    /// ([`ChefWorld`]).
    #[serde(rename = "chefworld:seed", alias = "chefworld")]
    ChefWorld {
        /// The recipes by name, `soup` and `salad` or ingredient lists (default the paper's).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        recipes: Option<Vec<String>>,
        /// The horizon.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        horizon: Option<usize>,
        /// The prior over the recipes.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        prior: Option<Vec<f64>>,
        /// γ.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        discount: Option<f64>,
    },
    /// `chefworld:counts`: the count encoding ([`CountChefWorld`]).
    #[serde(rename = "chefworld:counts")]
    Counts {
        /// The recipes as counts per ingredient, all of one length (default Table 1's).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        recipes: Option<Vec<Vec<u8>>>,
        /// The most of one ingredient (default 2).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        cap: Option<u8>,
        /// The horizon (default 2).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        horizon: Option<usize>,
        /// The prior over the recipes.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        prior: Option<Vec<f64>>,
        /// γ.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        discount: Option<f64>,
    },
    /// `buttons`: the buttons game ([`Buttons`]).
    #[serde(rename = "buttons")]
    Buttons {
        /// The salience (default 0).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        salience: Option<f64>,
    },
    /// `redblue`: the red-blue assistance game ([`RedBlue`]).
    #[serde(rename = "redblue")]
    RedBlue {},
    /// `off-switch`: the off-switch game ([`OffSwitch`]).
    #[serde(rename = "off-switch")]
    OffSwitch {
        /// The support of the action's utility `U` (default −1, 0.5, 1).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        utilities: Option<Vec<f64>>,
        /// The prior over the utilities (default uniform).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        prior: Option<Vec<f64>>,
    },
    /// `wormy-apples`: the wormy apples assistance game ([`WormyApples`]), with the code's
    /// human.
    #[serde(rename = "wormy-apples")]
    WormyApples {
        /// Whether she answers only at the start (default false).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        two_phase: Option<bool>,
        /// γ (default 0.99).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        discount: Option<f64>,
    },
    /// `meal-choice`: the meal choice assistance game ([`MealChoice`]), with the code's
    /// human.
    #[serde(rename = "meal-choice")]
    MealChoice {
        /// The time from which she answers (default 3).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        feedback_time: Option<usize>,
    },
    /// `wardrobe`: the wardrobe assistance game ([`Wardrobe`]), with the code's human.
    #[serde(rename = "wardrobe")]
    Wardrobe {},
}

impl BuiltIn {
    /// The built-ins' names, `chefworld` being `chefworld:seed`'s alias.
    pub const NAMES: [&'static str; 10] = [
        "table1",
        "chefworld:seed",
        "chefworld",
        "chefworld:counts",
        "buttons",
        "off-switch",
        "redblue",
        "wormy-apples",
        "meal-choice",
        "wardrobe",
    ];

    /// The built-in `name` with every setting at its default.
    ///
    /// # Errors
    /// [`SpecError::UnknownName`] unless `name` is one of [`BuiltIn::NAMES`].
    pub fn named(name: &str) -> Result<Self, SpecError> {
        // Every key is optional: the name alone is the spec of the game's defaults.
        let unknown =
            |_| SpecError::UnknownName { what: "built-in game", name: name.into(), expected: Self::NAMES.to_vec() };
        serde_json::from_value(serde_json::json!({ "name": name })).map_err(unknown)
    }

    /// The game's name (`chefworld:seed` for the seed ChefWorld).
    pub fn name(&self) -> &'static str {
        match self {
            BuiltIn::Table1 { .. } => "table1",
            BuiltIn::ChefWorld { .. } => "chefworld:seed",
            BuiltIn::Counts { .. } => "chefworld:counts",
            BuiltIn::Buttons { .. } => "buttons",
            BuiltIn::OffSwitch { .. } => "off-switch",
            BuiltIn::RedBlue {} => "redblue",
            BuiltIn::WormyApples { .. } => "wormy-apples",
            BuiltIn::MealChoice { .. } => "meal-choice",
            BuiltIn::Wardrobe {} => "wardrobe",
        }
    }

    /// The keys the game takes.
    pub fn keys(&self) -> &'static [&'static str] {
        match self {
            BuiltIn::Table1 { .. } => &["prior"],
            BuiltIn::ChefWorld { .. } => &["recipes", "horizon", "prior", "discount"],
            BuiltIn::Counts { .. } => &["recipes", "cap", "horizon", "prior", "discount"],
            BuiltIn::Buttons { .. } => &["salience"],
            BuiltIn::OffSwitch { .. } => &["utilities", "prior"],
            BuiltIn::RedBlue {} | BuiltIn::Wardrobe {} => &[],
            BuiltIn::WormyApples { .. } => &["two_phase", "discount"],
            BuiltIn::MealChoice { .. } => &["feedback_time"],
        }
    }

    /// Checks that the game takes `key`; `game` names the game in the error (as the user
    /// wrote it).
    ///
    /// # Errors
    /// [`SpecError::UnknownKey`] for a key the game does not take.
    pub fn check_key(&self, game: &str, key: &str) -> Result<(), SpecError> {
        if self.keys().contains(&key) {
            return Ok(());
        }
        Err(SpecError::UnknownKey { game: game.to_string(), key: key.to_string(), keys: self.keys().to_vec() })
    }

    /// Sets `key` from its text: a number, an integer, `true` or `false`, a comma-separated
    /// list (a prior, the seed ChefWorld's recipe names, a count recipe) or count recipes
    /// separated by `;`.
    ///
    /// # Errors
    /// [`SpecError::UnknownKey`] for a key the game does not take; [`SpecError::InvalidValue`]
    /// for text that does not read as the key's value.
    pub fn set_text(&mut self, key: &str, text: &str) -> Result<(), SpecError> {
        self.check_key(self.name(), key)?;
        match (self, key) {
            (
                BuiltIn::Table1 { prior }
                | BuiltIn::ChefWorld { prior, .. }
                | BuiltIn::Counts { prior, .. }
                | BuiltIn::OffSwitch { prior, .. },
                "prior",
            ) => *prior = Some(floats(text, "prior")?),
            (BuiltIn::OffSwitch { utilities, .. }, "utilities") => *utilities = Some(floats(text, "utilities")?),
            (BuiltIn::ChefWorld { recipes, .. }, "recipes") => {
                *recipes = Some(text.split(',').map(|x| x.trim().to_string()).collect());
            }
            (BuiltIn::ChefWorld { horizon, .. } | BuiltIn::Counts { horizon, .. }, "horizon") => {
                *horizon = Some(integer(text, "horizon")?);
            }
            (
                BuiltIn::ChefWorld { discount, .. }
                | BuiltIn::Counts { discount, .. }
                | BuiltIn::WormyApples { discount, .. },
                "discount",
            ) => *discount = Some(float(text, "discount")?),
            (BuiltIn::Counts { recipes, .. }, "recipes") => {
                *recipes = Some(
                    text.split(';')
                        .map(|v| v.split(',').map(|x| byte(x, "recipe count")).collect())
                        .collect::<Result<_, _>>()?,
                );
            }
            (BuiltIn::Counts { cap, .. }, "cap") => *cap = Some(byte(text, "cap")?),
            (BuiltIn::Buttons { salience }, "salience") => *salience = Some(float(text, "salience")?),
            (BuiltIn::WormyApples { two_phase, .. }, "two_phase") => *two_phase = Some(boolean(text, "two_phase")?),
            (BuiltIn::MealChoice { feedback_time }, "feedback_time") => {
                *feedback_time = Some(integer(text, "feedback_time")?);
            }
            _ => unreachable!("check_key accepted only the game's keys"),
        }
        Ok(())
    }

    /// The game, compiled as a tabular game in the domain's own names.
    ///
    /// # Errors
    /// The library's errors for a setting out of range (an unknown recipe, a prior that is
    /// not a distribution, a horizon of 0, …).
    pub fn compile(&self) -> crate::Result<CompiledGame<TabularGame>> {
        self.build(false).map(|(game, _)| game)
    }

    /// The game, compiled as [`compile`](Self::compile) does, with the game's own human if
    /// it has one: the human of the code the game comes from, given as data
    /// ([`LiteralHuman::from_policy`]), for the assistance games of Shah et al.
    /// ([`RedBlue::human_policy`], [`WormyApples::human_policy`],
    /// [`MealChoice::human_policy`], [`Wardrobe::human_policy`]). [`HumanModel::given`](crate::human::HumanModel::given)
    /// makes it the human of a solve; the front ends use it when no human is named.
    ///
    /// ```
    /// use cirl::prelude::*;
    /// use cirl::spec::BuiltIn;
    /// let (game, human) = BuiltIn::named("redblue")?.compile_with_human()?;
    /// let sol = ExactSolver::new(HumanModel::given(human.unwrap())).solve(&game, Run::default())?;
    /// assert!((sol.expected_value() - 1.71).abs() < 1e-12); // γ·1 + γ²·1, by hand
    /// assert!(BuiltIn::named("table1")?.compile_with_human()?.1.is_none());
    /// # Ok::<(), cirl::spec::SpecError>(())
    /// ```
    ///
    /// # Errors
    /// As [`compile`](Self::compile).
    pub fn compile_with_human(&self) -> crate::Result<(CompiledGame<TabularGame>, Option<LiteralHuman>)> {
        self.build(true)
    }

    /// The game, and its own human if `human` asks for it and the game has one.
    fn build(&self, human: bool) -> crate::Result<(CompiledGame<TabularGame>, Option<LiteralHuman>)> {
        let game = match self {
            BuiltIn::Table1 { prior } => {
                let w = CountChefWorld::table1();
                let w = if let Some(p) = prior { w.with_prior(p.clone())? } else { w };
                tabular(&CompiledGame::new(&w)?, count_label)
            }
            BuiltIn::ChefWorld { recipes, horizon, prior, discount } => {
                let w = match recipes {
                    Some(r) => ChefWorld::new(r.iter().map(|x| Recipe::parse(x.trim())).collect::<Result<_, _>>()?)?,
                    None => ChefWorld::paper(),
                };
                let w = if let Some(h) = horizon { w.with_horizon(*h)? } else { w };
                let w = if let Some(d) = discount { w.with_discount(*d)? } else { w };
                let w = if let Some(p) = prior { w.with_prior(p.clone())? } else { w };
                tabular(&CompiledGame::new(&w)?, chef_label)
            }
            BuiltIn::Counts { recipes, cap, horizon, prior, discount } => {
                let recipes = recipes.clone().unwrap_or_else(|| CountChefWorld::table1().recipes().to_vec());
                let n = recipes.first().map_or(0, Vec::len);
                let horizon = horizon.unwrap_or(2);
                let w = CountChefWorld::new(n, cap.unwrap_or(2), recipes, horizon)?;
                let w = if let Some(d) = discount { w.with_discount(*d, Some(horizon))? } else { w };
                let w = if let Some(p) = prior { w.with_prior(p.clone())? } else { w };
                tabular(&CompiledGame::new(&w)?, count_label)
            }
            BuiltIn::OffSwitch { utilities, prior } => {
                let default = OffSwitch::default_game();
                let utilities = utilities.clone().unwrap_or_else(|| default.utilities().to_vec());
                let prior = prior.clone().unwrap_or_else(|| vec![1.0 / utilities.len().max(1) as f64; utilities.len()]);
                tabular(&CompiledGame::new(&OffSwitch::new(utilities, prior)?)?, |l: Label<'_, OffSwitch>| match l {
                    Label::State(_, done) => (if *done { "done" } else { "start" }).to_string(),
                    Label::Human(_, _, a) => a.to_string(),
                    Label::Robot(_, _, a) => a.to_string(),
                    Label::Objective(_, o) => o.clone(),
                })
            }
            BuiltIn::RedBlue {} => {
                let label = |l: Label<'_, RedBlue>| match l {
                    Label::State(_, s) => s.to_string(),
                    Label::Human(_, _, c) | Label::Objective(_, c) => format!("{c:?}").to_lowercase(),
                    Label::Robot(_, _, a) => a.to_string(),
                };
                return with_own(
                    &RedBlue,
                    human.then_some(|s: &_, r: &_, th: &_| RedBlue.human_policy(s, r, th)),
                    label,
                );
            }
            BuiltIn::WormyApples { two_phase, discount } => {
                let wormy = WormyApples::new(two_phase.unwrap_or(false), discount.unwrap_or(0.99))?;
                return with_own(&wormy, human.then_some(|s: &_, r: &_, th: &_| wormy.human_policy(s, r, th)), shown);
            }
            BuiltIn::MealChoice { feedback_time } => {
                let meal = MealChoice::new(feedback_time.unwrap_or(3))?;
                return with_own(&meal, human.then_some(|s: &_, r: &_, th: &_| meal.human_policy(s, r, th)), shown);
            }
            BuiltIn::Wardrobe {} => {
                let w = Wardrobe::new();
                return with_own(&w, human.then_some(|s: &_, r: &_, th: &_| w.human_policy(s, r, th)), shown);
            }
            BuiltIn::Buttons { salience } => {
                tabular(&CompiledGame::new(&Buttons::new(salience.unwrap_or(0.0))?)?, |l: Label<'_, Buttons>| match l {
                    Label::State(_, s) => format!("{s:?}").to_lowercase(),
                    Label::Human(_, _, a) | Label::Robot(_, _, a) => a.to_string().to_lowercase(),
                    Label::Objective(_, o) => format!("wants {o:?}").to_lowercase(),
                })
            }
        };
        Ok((game?, None))
    }
}

/// The tabular game of `domain` in the names of `label`, with its own human `policy`
/// given as data (stationary) when it is asked for.
fn with_own<G: CirlGame>(
    domain: &G,
    policy: Option<impl Fn(&G::State, &G::RobotAction, &G::Objective) -> Vec<f64>>,
    label: impl Fn(Label<'_, G>) -> String,
) -> crate::Result<(CompiledGame<TabularGame>, Option<LiteralHuman>)> {
    let typed = CompiledGame::new(domain)?;
    let human = policy.map(|p| LiteralHuman::from_policy(&typed, false, |_, s, r, th| p(s, r, th))).transpose()?;
    Ok((tabular(&typed, label)?, human))
}

/// A label by the `Display` of the game's states, actions and objectives.
fn shown<G>(l: Label<'_, G>) -> String
where
    G: CirlGame,
    G::State: std::fmt::Display,
    G::HumanAction: std::fmt::Display,
    G::RobotAction: std::fmt::Display,
    G::Objective: std::fmt::Display,
{
    match l {
        Label::State(_, s) => s.to_string(),
        Label::Human(_, _, a) => a.to_string(),
        Label::Robot(_, _, a) => a.to_string(),
        Label::Objective(_, o) => o.to_string(),
    }
}

fn tabular<G: CirlGame>(
    game: &CompiledGame<G>,
    label: impl Fn(Label<'_, G>) -> String,
) -> crate::Result<CompiledGame<TabularGame>> {
    CompiledGame::new(&TabularGame::from_compiled(game, label)?)
}

fn count_label(l: Label<'_, CountChefWorld>) -> String {
    match l {
        Label::State(_, s) => s.to_string(),
        Label::Human(_, _, a) | Label::Robot(_, _, a) => a.to_string(),
        Label::Objective(_, o) => CountChefWorld::recipe_name(o),
    }
}

fn chef_label(l: Label<'_, ChefWorld>) -> String {
    match l {
        Label::State(_, s) => s.to_string(),
        Label::Human(_, _, a) => format!("{a:?}").to_lowercase(),
        Label::Robot(_, _, a) => format!("{a:?}").to_lowercase(),
        Label::Objective(_, o) => o.name().to_string(),
    }
}

/// A number from text.
///
/// # Errors
/// [`SpecError::InvalidValue`] naming `what` unless it is a finite number.
pub fn float(text: &str, what: &str) -> Result<f64, SpecError> {
    match text.trim().parse::<f64>() {
        Ok(x) if x.is_finite() => Ok(x),
        _ => Err(invalid(text, what, "a finite number")),
    }
}

/// A comma-separated list of numbers.
///
/// # Errors
/// As [`float`].
pub fn floats(text: &str, what: &str) -> Result<Vec<f64>, SpecError> {
    text.split(',').map(|x| float(x, what)).collect()
}

/// `true` or `false`.
fn boolean(text: &str, what: &str) -> Result<bool, SpecError> {
    match text.trim() {
        "true" => Ok(true),
        "false" => Ok(false),
        _ => Err(invalid(text, what, "true or false")),
    }
}

/// A count from 0 to 255 (the count encoding's cells).
fn byte(text: &str, what: &str) -> Result<u8, SpecError> {
    text.trim().parse::<u8>().map_err(|_| invalid(text, what, "an integer from 0 to 255"))
}

/// An integer ≥ 0.
fn integer(text: &str, what: &str) -> Result<usize, SpecError> {
    text.trim().parse::<usize>().map_err(|_| invalid(text, what, "an integer ≥ 0"))
}

fn invalid(text: &str, what: &str, expected: &'static str) -> SpecError {
    SpecError::InvalidValue { what: what.to_string(), text: text.to_string(), expected }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::game::Views;

    #[test]
    fn text_and_serde_give_the_same_spec() {
        let mut a = BuiltIn::named("chefworld").unwrap();
        a.set_text("recipes", "salad, soup").unwrap();
        a.set_text("prior", "0.8,0.2").unwrap();
        let json = serde_json::to_string(&a).unwrap();
        assert_eq!(json, r#"{"name":"chefworld:seed","recipes":["salad","soup"],"prior":[0.8,0.2]}"#);
        let b: BuiltIn =
            serde_json::from_str(r#"{"name":"chefworld","prior":[0.8,0.2],"recipes":["salad","soup"]}"#).unwrap();
        assert_eq!(a, b);
        assert_eq!(a.compile().unwrap().objectives(), ["salad", "soup"]);
        let table1: BuiltIn = serde_json::from_str(r#"{"name":"table1"}"#).unwrap();
        assert_eq!(table1, BuiltIn::named("table1").unwrap());
        assert!(serde_json::from_str::<BuiltIn>(r#"{"name":"table1","horizon":3}"#).is_err());
        assert!(serde_json::from_str::<BuiltIn>(r#"{"name":"chess"}"#).is_err());
    }

    #[test]
    fn bad_keys_and_values_are_typed_errors() {
        let mut t = BuiltIn::named("table1").unwrap();
        let e = t.set_text("horizon", "3").unwrap_err();
        assert_eq!(e.to_string(), "table1: unknown key \"horizon\" (keys: prior)");
        let e = t.set_text("prior", "0.5,x").unwrap_err();
        assert_eq!(e.to_string(), "invalid prior \"x\": expected a finite number");
        let mut c = BuiltIn::named("chefworld:counts").unwrap();
        assert!(matches!(c.set_text("cap", "300"), Err(SpecError::InvalidValue { .. })));
        assert!(matches!(BuiltIn::named("chess"), Err(SpecError::UnknownName { .. })));
        let bad = BuiltIn::Buttons { salience: Some(f64::NAN) };
        assert!(matches!(bad.compile(), Err(crate::Error::InvalidParameter { .. })));
    }

    #[test]
    fn the_assistance_games_read_their_keys_and_come_with_their_human() {
        let mut w = BuiltIn::named("wormy-apples").unwrap();
        w.set_text("two_phase", "true").unwrap();
        w.set_text("discount", "0.9").unwrap();
        assert_eq!(w, BuiltIn::WormyApples { two_phase: Some(true), discount: Some(0.9) });
        assert_eq!(serde_json::to_string(&w).unwrap(), r#"{"name":"wormy-apples","two_phase":true,"discount":0.9}"#);
        let e = w.set_text("two_phase", "True").unwrap_err();
        assert_eq!(e.to_string(), "invalid two_phase \"True\": expected true or false");
        let bad = BuiltIn::WormyApples { two_phase: None, discount: Some(0.0) };
        assert!(matches!(bad.compile(), Err(crate::Error::InvalidParameter { name: "discount", .. })));
        let mut m = BuiltIn::named("meal-choice").unwrap();
        m.set_text("feedback_time", "4").unwrap();
        assert_eq!(m, BuiltIn::MealChoice { feedback_time: Some(4) });
        assert!(matches!(m.set_text("feedback_time", "-1"), Err(SpecError::InvalidValue { .. })));
        let late = BuiltIn::MealChoice { feedback_time: Some(7) };
        assert!(matches!(late.compile(), Err(crate::Error::InvalidParameter { name: "feedback_time", .. })));
        let e = BuiltIn::named("wardrobe").unwrap().set_text("size", "4").unwrap_err();
        assert!(matches!(e, SpecError::UnknownKey { .. }));
        for name in ["wormy-apples", "meal-choice", "wardrobe"] {
            let (game, human) = BuiltIn::named(name).unwrap().compile_with_human().unwrap();
            assert_eq!(human.unwrap().fingerprint(), game.tables().fingerprint(), "{name}");
        }
    }
}
