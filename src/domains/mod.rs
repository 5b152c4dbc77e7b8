//! Built-in domains: the two ChefWorld encodings of the paper's §3.
//!
//! - [`ChefWorld`]: the kitchen as the paper's text describes it (spinach, tomatoes,
//!   bread; only the robot purées and toasts), the setting of Figure 1.
//! - [`CountChefWorld`]: n ingredients counted up to a cap, the encoding behind Table 1
//!   ([`CountChefWorld::table1`]).

mod chef;
mod counts;

pub use chef::{Bread, ChefHumanAction, ChefRobotAction, ChefWorld, Kitchen, Recipe, Spinach, Tomatoes};
pub use counts::{CountAction, CountChefWorld, CountState, RUIN_REWARD};
