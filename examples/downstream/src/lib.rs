//! A user's crate: a coffee-bar CIRL game written against `cirl`'s traits, in its own
//! types, with nothing of the numerics stack imported but `cirl` itself.
//!
//! The human wants espresso, a latte or tea; the robot does not know which. On the first
//! turn she may point at the beans, the milk or the kettle, or wait; on the second the
//! robot makes a drink. The team is paid 1 for the drink she wanted, and she likes to
//! point at what her drink is made of (a small bonus, `salience`: the focal point that
//! makes one signalling convention the natural one, paper §4).

use cirl::prelude::*;

/// What she wants: the objective θ.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum Drink {
    /// A shot of espresso.
    Espresso,
    /// Espresso with steamed milk.
    Latte,
    /// A cup of tea.
    Tea,
}

/// Where the bar is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum Bar {
    /// She is ordering.
    Ordering,
    /// The robot makes a drink.
    Serving,
    /// Served.
    Done,
}

/// Her actions.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum Gesture {
    /// Point at the coffee beans.
    Beans,
    /// Point at the milk.
    Milk,
    /// Point at the kettle.
    Kettle,
    /// Do nothing.
    Wait,
}

/// The robot's actions.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum Serve {
    /// Do nothing.
    Wait,
    /// Make this drink.
    Make(Drink),
}

/// The game, with the bonus for pointing at the drink's ingredient.
#[derive(Debug, Clone, PartialEq)]
pub struct CoffeeBar {
    /// The bonus for pointing at beans (espresso), milk (latte) or the kettle (tea).
    pub salience: f64,
}

const DRINKS: [Drink; 3] = [Drink::Espresso, Drink::Latte, Drink::Tea];

impl CirlGame for CoffeeBar {
    type State = Bar;
    type HumanAction = Gesture;
    type RobotAction = Serve;
    type Objective = Drink;
    type Reward = f64;

    fn initial_state(&self) -> Bar {
        Bar::Ordering
    }
    fn objectives(&self) -> Vec<Drink> {
        DRINKS.to_vec()
    }
    fn prior(&self) -> Vec<f64> {
        vec![1.0 / 3.0; 3]
    }
    fn human_actions(&self, s: &Bar) -> Vec<Gesture> {
        match s {
            Bar::Ordering => vec![Gesture::Wait, Gesture::Beans, Gesture::Milk, Gesture::Kettle],
            _ => vec![Gesture::Wait],
        }
    }
    fn robot_actions(&self, s: &Bar) -> Vec<Serve> {
        match s {
            Bar::Serving => DRINKS.iter().map(|&d| Serve::Make(d)).collect(),
            _ => vec![Serve::Wait],
        }
    }
    fn transition(&self, s: &Bar, _: &Gesture, _: &Serve) -> Vec<(Bar, f64)> {
        vec![(if *s == Bar::Ordering { Bar::Serving } else { Bar::Done }, 1.0)]
    }
    fn reward(&self, _: &Bar, h: &Gesture, r: &Serve, want: &Drink) -> f64 {
        let natural = matches!(
            (h, want),
            (Gesture::Beans, Drink::Espresso) | (Gesture::Milk, Drink::Latte) | (Gesture::Kettle, Drink::Tea)
        );
        f64::from(*r == Serve::Make(*want)) + self.salience * f64::from(natural)
    }
    fn is_terminal(&self, s: &Bar) -> bool {
        *s == Bar::Done
    }
    fn discount(&self) -> f64 {
        1.0
    }
    fn horizon(&self) -> Option<usize> {
        Some(2)
    }
}

/// The pedagogic (CIRL) and the literal (IRL) solutions at rationality β.
///
/// # Errors
/// The crate's errors for a bad β or game.
pub fn solve_both(
    game: &CompiledGame<CoffeeBar>,
    beta: f64,
) -> cirl::Result<(cirl::solver::TreeSolution, cirl::solver::TreeSolution)> {
    let rule = Boltzmann::new(beta)?;
    Ok((
        ExactSolver::new(HumanModel::pedagogic(rule)).solve(game, Run::default())?,
        ExactSolver::new(HumanModel::literal(rule)).solve(game, Run::default())?,
    ))
}

/// A belief update of the user's own: Bayes' rule with the likelihood clipped below at
/// `floor` (a robot that never rules an objective out entirely). It is not eq. 2, and
/// the crate's law checker says so.
///
/// # Errors
/// The belief's errors for a likelihood of the wrong length or with bad entries.
pub fn cautious_update(b: &Belief, likelihood: &[f64], floor: f64) -> cirl::Result<Belief> {
    let clipped: Vec<f64> = likelihood.iter().map(|l| l.max(floor)).collect();
    if likelihood.len() != b.len() || likelihood.iter().any(|l| !(l.is_finite() && *l >= 0.0)) {
        return b.update(likelihood);
    }
    b.update(&clipped)
}
