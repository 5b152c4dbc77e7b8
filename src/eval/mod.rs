//! Evaluation and simulation of a solved game.
//!
//! - [`evaluate`]: the exact expected value of a [`Solution`]'s policies, by enumerating
//!   every human and nature branch and re-deriving the robot's belief with eq. 2;
//! - [`rollout`]: seeded Monte Carlo episodes for a given true objective;
//! - [`most_likely_episode`]: the single most probable episode for a true objective;
//! - [`closed_loop`]: episodes of an online [`Robot`] (reading an exact, grid or plan
//!   solution, or replanning with POMCP) against a [`SimulatedHuman`] who may follow
//!   another model than the robot assumes.

mod closed_loop;
mod forward;
mod simulate;

pub use closed_loop::{GridRobot, PlanRobot, PomcpRobot, Robot, SimulatedHuman, TreeRobot, closed_loop};
pub use forward::{Evaluation, evaluate};
pub use simulate::{Step, Trajectory, most_likely_episode, rollout};

use crate::error::{Error, Result};
use crate::game::Tables;
use crate::solver::{Node, Solution};

/// Checks that `solution` has one value per objective of `tables`.
fn check_objectives(tables: &Tables, solution: &Solution) -> Result<()> {
    let (nt, found) = (tables.num_objectives(), solution.prior().len());
    if found != nt {
        return Err(Error::LengthMismatch { what: "solution prior", expected: nt, found });
    }
    Ok(())
}

/// The solution's node for `(t, s, b)`, checked to fit the game's action sets (a solution
/// of another game would otherwise index out of range).
fn node_at<'a>(tables: &Tables, solution: &'a Solution, t: usize, s: usize, b: &[f64]) -> Result<&'a Node> {
    let id = solution
        .lookup(t, s, b)
        .ok_or_else(|| Error::Unknown { what: "solution node", label: format!("turn {t}, state {s}, belief {b:?}") })?;
    let node = solution.node(id);
    if node.state != s
        || tables.is_terminal(s)
        || node.robot_action >= tables.num_robot_actions(s)
        || node.human_policy.ncols() != tables.num_human_actions(s)
        || node.human_policy.nrows() != tables.num_objectives()
    {
        return Err(Error::Unknown { what: "solution node for this game", label: format!("state {s}") });
    }
    Ok(node)
}
