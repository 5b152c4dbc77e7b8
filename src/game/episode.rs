//! Episodes: the id-level [`Trajectory`] that simulations produce, and its typed view
//! [`Episode`] in the user's own types.

use std::fmt;

use crate::belief::Belief;

use super::{CirlGame, HumanActionId, ObjectiveId, RobotActionId, StateId};

/// One turn of a [`Trajectory`], in ids.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[non_exhaustive]
pub struct Step {
    /// The turn, from 0.
    pub turn: usize,
    /// The state at the start of the turn.
    pub state: StateId,
    /// The robot's belief at the start of the turn (before the human acts).
    pub belief: Belief,
    /// The robot's action.
    pub robot_action: RobotActionId,
    /// The human's action, after she saw the robot's.
    pub human_action: HumanActionId,
    /// `r(s, a_H, a_R; θ)` for the true θ.
    pub reward: f64,
    /// The state after the turn.
    pub next_state: StateId,
}

/// An episode for one true objective, in ids; [`CompiledGame::episode`](super::CompiledGame::episode)
/// gives its typed view.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[non_exhaustive]
pub struct Trajectory {
    /// The true objective θ.
    pub objective: ObjectiveId,
    /// The turns played.
    pub steps: Vec<Step>,
    /// The state the episode ended in.
    pub final_state: StateId,
    /// The robot's belief at the end (after the last human action).
    pub final_belief: Belief,
    /// `Σ_t γ^t r_t`.
    pub discounted_return: f64,
    /// The probability of this episode under the human's policy and T: the product of the
    /// probabilities of the human's and nature's choices.
    pub probability: f64,
    /// The fingerprint of the game it was played on ([`super::Tables::fingerprint`]).
    pub fingerprint: u64,
}

/// One turn of an [`Episode`], in the user's types.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(bound(
        serialize = "G::State: serde::Serialize, G::HumanAction: serde::Serialize, G::RobotAction: serde::Serialize, G::Objective: serde::Serialize",
        deserialize = "G::State: serde::Deserialize<'de>, G::HumanAction: serde::Deserialize<'de>, G::RobotAction: serde::Deserialize<'de>, G::Objective: serde::Deserialize<'de>"
    ))
)]
#[non_exhaustive]
pub struct EpisodeStep<G: CirlGame> {
    /// The turn, from 0.
    pub turn: usize,
    /// The state at the start of the turn.
    pub state: G::State,
    /// The robot's belief at the start of the turn, per objective.
    pub belief: Vec<(G::Objective, f64)>,
    /// The robot's action.
    pub robot_action: G::RobotAction,
    /// The human's action.
    pub human_action: G::HumanAction,
    /// The reward of the turn for the true objective.
    pub reward: f64,
    /// The state after the turn.
    pub next_state: G::State,
}

/// An episode in the user's types: what [`crate::eval::rollout`],
/// [`crate::eval::most_likely_episode`] and [`crate::eval::closed_loop`] return. Its
/// `Display` prints one line per turn.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(bound(
        serialize = "G::State: serde::Serialize, G::HumanAction: serde::Serialize, G::RobotAction: serde::Serialize, G::Objective: serde::Serialize",
        deserialize = "G::State: serde::Deserialize<'de>, G::HumanAction: serde::Deserialize<'de>, G::RobotAction: serde::Deserialize<'de>, G::Objective: serde::Deserialize<'de>"
    ))
)]
#[non_exhaustive]
pub struct Episode<G: CirlGame> {
    /// The true objective.
    pub objective: G::Objective,
    /// The turns played.
    pub steps: Vec<EpisodeStep<G>>,
    /// The state the episode ended in.
    pub final_state: G::State,
    /// The robot's belief at the end, per objective.
    pub final_belief: Vec<(G::Objective, f64)>,
    /// `Σ_t γ^t r_t`.
    pub discounted_return: f64,
    /// The probability of this episode under the human's policy and T; `None` if a
    /// transition of it was only sampled ([`Model::sample_next`](super::Model::sample_next)).
    pub probability: Option<f64>,
}

impl<G: CirlGame> Episode<G> {
    /// The robot's belief in the true objective before each turn and at the end: the curve
    /// of the paper's Figure 1.
    pub fn belief_in_truth(&self) -> Vec<f64> {
        let of = |b: &[(G::Objective, f64)]| b.iter().find(|(o, _)| *o == self.objective).map_or(0.0, |(_, p)| *p);
        self.steps.iter().map(|s| of(&s.belief)).chain(std::iter::once(of(&self.final_belief))).collect()
    }
}

impl<G: CirlGame> fmt::Display for Episode<G> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "true objective {:?}", self.objective)?;
        for st in &self.steps {
            let belief: Vec<String> = st.belief.iter().map(|(o, p)| format!("{o:?} {p:.4}")).collect();
            let (turn, state, belief, reward) = (st.turn + 1, &st.state, belief.join(", "), st.reward);
            let (robot, human) = (&st.robot_action, &st.human_action);
            writeln!(
                f,
                "turn {turn}: {state:?}; belief [{belief}]; robot {robot:?}, human {human:?}; reward {reward}"
            )?;
        }
        let belief: Vec<String> = self.final_belief.iter().map(|(o, p)| format!("{o:?} {p:.4}")).collect();
        write!(f, "end: {:?}; belief [{}]; return {}", self.final_state, belief.join(", "), self.discounted_return)
    }
}
