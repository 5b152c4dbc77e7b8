//! Built-in domains: the two ChefWorld encodings of the paper's §3, and the button game of
//! its §4.
//!
//! - [`ChefWorld`]: the kitchen as the paper's text describes it (spinach, tomatoes,
//!   bread; only the robot purées and toasts), the setting of Figure 1.
//! - [`CountChefWorld`]: n ingredients counted up to a cap, the encoding behind Table 1
//!   ([`CountChefWorld::table1`]).
//! - [`Buttons`]: press a button, then the robot fetches; the game of conventions.
//! - [`RedBlue`]: the red-blue assistance game of Shah et al.'s code (2020): wait until
//!   she has shown her colour, then fetch it.
//! - [`OffSwitch`]: the off-switch game of Hadfield-Menell et al. (2017): act, switch off,
//!   or wait and let the human decide.
//! - [`WormyApples`]: the wormy apples of Shah et al.'s code: ask where the worms go only
//!   when there are worms.
//! - [`MealChoice`]: the meal choice of Shah et al.'s code: ask which pie she likes once she
//!   is back, rather than guess.
//! - [`Wardrobe`]: the wardrobe of Shah et al.'s code: push it, together, to her corner.

mod buttons;
mod chef;
mod counts;
mod meal_choice;
mod off_switch;
mod redblue;
mod wardrobe;
mod wormy_apples;

pub use buttons::{ButtonAction, ButtonPhase, Buttons, Colour};
pub use chef::{Bread, ChefHumanAction, ChefRobotAction, ChefWorld, Kitchen, Recipe, Spinach, Tomatoes};
pub use counts::{CountAction, CountChefWorld, CountState, RUIN_REWARD};
pub use meal_choice::{Meal, MealChoice, MealHuman, MealRobot, MealState, Pie};
pub use off_switch::{OffSwitch, OffSwitchHuman, OffSwitchRobot};
pub use redblue::{RedBlue, RedBlueRobot, RedBlueState, Walk};
pub use wardrobe::{Direction, GridCell, Wardrobe, WardrobeState};
pub use wormy_apples::{Bin, WormyApples, WormyHuman, WormyRobot, WormyState};
