//! Rollouts: how a simulation plays out below the tree's leaves.

use std::fmt;
use std::sync::Arc;

use nalgebra::DVectorView;
use rand::RngExt;

use super::model::Reader;
use super::search::Run;
use crate::error::{Result, unsupported};
use crate::game::Model;
use crate::game::{ActionPair, ObjectiveId, StateId, Tables};
use crate::{prob, robot};

/// A user rollout policy: `(tables, turn, state, sampled θ, rng) → (a_R, a_H)`. An action
/// that the state does not have is an [`Error::IdOutOfRange`](crate::Error::IdOutOfRange)
/// from the search.
pub type RolloutFn = dyn Fn(&Tables, usize, StateId, ObjectiveId, &mut dyn rand::Rng) -> ActionPair + Send + Sync;

/// The policy that plays out a simulation below the tree's leaves.
///
/// # Example
/// ```
/// use cirl::game::{ActionPair, HumanActionId, RobotActionId};
/// use cirl::solver::Rollout;
/// let _ = Rollout::Literal;
/// let wait = Rollout::custom(|_tables, _t, _s, _theta, _rng| ActionPair::new(RobotActionId::new(0), HumanActionId::new(0)));
/// assert!(format!("{wait:?}").contains("Custom"));
/// ```
#[derive(Clone, Default)]
#[non_exhaustive]
pub enum Rollout {
    /// No rollout: value 0 below the leaves.
    None,
    /// Both agents uniformly at random.
    Uniform,
    /// The full-information team game of the sampled θ: the robot takes
    /// `argmax_aR Σ_aH π_lit·Q_lit` and the human samples π_lit (a heuristic; the robot
    /// in the tree never sees θ). It is the default because it guides the search well
    /// (on seed ChefWorld at horizon 5 its POMCP policy reaches the exact optimum, the
    /// uniform rollout's does not), but its returns are optimistic: the rollout robot
    /// knows θ, so a root estimate from a search that ends mostly in rollouts can exceed
    /// what any robot earns ([`Search::value`](super::Search::value)).
    #[default]
    Literal,
    /// A user policy.
    Custom(Arc<RolloutFn>),
}

impl Rollout {
    /// Wraps a closure as [`Rollout::Custom`].
    pub fn custom(
        f: impl Fn(&Tables, usize, StateId, ObjectiveId, &mut dyn rand::Rng) -> ActionPair + Send + Sync + 'static,
    ) -> Self {
        Self::Custom(Arc::new(f))
    }
}

impl fmt::Debug for Rollout {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::None => write!(f, "None"),
            Self::Uniform => write!(f, "Uniform"),
            Self::Literal => write!(f, "Literal"),
            Self::Custom(_) => write!(f, "Custom(..)"),
        }
    }
}

/// The rollout from `(t, s)` at depth `depth` for objective θ.
pub(super) fn rollout<'a, M: Model>(
    run: &mut Run<'a, M>,
    mut t: usize,
    mut s: usize,
    theta: usize,
    mut depth: usize,
) -> Result<f64> {
    let (mut total, mut discount) = (0.0, 1.0);
    while depth < run.depth_limit && !run.model.terminal_at(s)? {
        if matches!(run.cfg.rollout, Rollout::None) {
            return Ok(0.0);
        }
        run.work.add(1)?;
        let (nr, nh) = run.model.expand_at(s)?;
        let (r, h) = match &run.cfg.rollout {
            Rollout::None => return Ok(0.0),
            Rollout::Uniform => (run.rng.random_range(0..nr), run.rng.random_range(0..nh)),
            Rollout::Literal => {
                let lit = run.literal_table()?;
                // Views into the table and the run's scratch: no allocation per rollout step.
                let column = |b: &'a [f64]| DVectorView::from_slice(&b[theta * nh..(theta + 1) * nh], nh);
                run.scores.clear();
                for a in 0..nr {
                    run.scores.push(column(lit.policy_block(t, s, a)?).dot(&column(lit.q_block(t, s, a)?)));
                }
                let r = robot::argmax_first(&run.scores);
                let pi = column(lit.policy_block(t, s, r)?);
                (r, prob::sample(nh, |h| pi[h], &mut run.rng))
            }
            Rollout::Custom(f) => {
                // A generative search refuses custom rollouts before it starts.
                let reason = "the rollout reads compiled tables";
                let tables =
                    run.model.tables().ok_or_else(|| unsupported("a custom rollout on a generative game", reason))?;
                let p = f(tables, t, StateId::new(s), ObjectiveId::new(theta), &mut run.rng);
                tables.check_pair(StateId::new(s), p)?;
                (p.robot.index(), p.human.index())
            }
        };
        let (reward, next) = run.model.step(s, r, h, theta, &mut run.rng)?;
        total += discount * reward;
        discount *= run.model.discount();
        s = next;
        t += 1;
        depth += 1;
    }
    Ok(total)
}
