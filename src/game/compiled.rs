//! Validation and compilation of a user's [`CirlGame`] into [`Tables`].

use std::collections::HashMap;
use std::collections::hash_map::Entry;

use super::{CirlGame, Tables};
use crate::error::{Error, Result};
use crate::prob;

/// Options of [`CompiledGame::with_options`].
///
/// # Example
/// ```
/// let opts = cirl::game::CompileOptions { max_states: 10_000 };
/// assert_eq!(opts.max_states, 10_000);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CompileOptions {
    /// Stop with [`Error::TooManyStates`] past this many reachable states (guards against
    /// games that are not finite).
    pub max_states: usize,
}

impl Default for CompileOptions {
    fn default() -> Self {
        Self { max_states: 1_000_000 }
    }
}

/// A validated game: the user's labels plus the dense [`Tables`] the solvers run on.
///
/// States are found by breadth-first search from `s0` through every transition with
/// positive probability, in the order of the actions; index 0 is `s0`.
///
/// # Example
/// ```
/// use cirl::domains::CountChefWorld;
/// use cirl::game::CompiledGame;
/// let game = CompiledGame::new(&CountChefWorld::table1()).unwrap();
/// assert_eq!(game.objectives().len(), 4);
/// let s0 = game.tables().initial_state();
/// assert_eq!(game.state(s0), &cirl::domains::CountState::Counts(vec![0, 0, 0]));
/// assert_eq!(game.state_index(&cirl::domains::CountState::Counts(vec![0, 0, 0])), Some(s0));
/// assert_eq!(game.objective_index(&vec![2, 0, 2]), Some(3));
/// assert_eq!(game.robot_actions(s0)[1], cirl::domains::CountAction::Add(0));
/// assert_eq!(game.human_actions(s0).len(), 4);
/// ```
#[derive(Debug)]
pub struct CompiledGame<G: CirlGame> {
    tables: Tables,
    states: Vec<G::State>,
    index: HashMap<G::State, usize>,
    objectives: Vec<G::Objective>,
    human_actions: Vec<Vec<G::HumanAction>>,
    robot_actions: Vec<Vec<G::RobotAction>>,
}

impl<G: CirlGame> Clone for CompiledGame<G> {
    fn clone(&self) -> Self {
        Self {
            tables: self.tables.clone(),
            states: self.states.clone(),
            index: self.index.clone(),
            objectives: self.objectives.clone(),
            human_actions: self.human_actions.clone(),
            robot_actions: self.robot_actions.clone(),
        }
    }
}

impl<G: CirlGame> CompiledGame<G> {
    /// Validates and compiles `game` with the default [`CompileOptions`].
    ///
    /// # Errors
    /// - [`Error::EmptySet`]: no objectives; a non-terminal state with no human or no
    ///   robot action; a transition with an empty support.
    /// - [`Error::InvalidProbability`], [`Error::NotADistribution`]: a transition or the
    ///   prior is not a distribution (negative, NaN, or not summing to 1 within
    ///   [`crate::tol::DISTRIBUTION_SUM`]).
    /// - [`Error::LengthMismatch`]: the prior's length is not |Θ|.
    /// - [`Error::NonFiniteReward`]: a NaN or infinite reward.
    /// - [`Error::InvalidParameter`]: γ ∉ [0, 1] or a horizon of 0.
    /// - [`Error::MissingHorizon`]: γ = 1 without a horizon.
    /// - [`Error::DuplicateLabel`]: an objective or an action listed twice.
    /// - [`Error::TooManyStates`]: more than [`CompileOptions::max_states`] states.
    ///
    /// # Example
    /// ```
    /// use cirl::{domains::ChefWorld, game::CompiledGame};
    /// assert_eq!(CompiledGame::new(&ChefWorld::paper()).unwrap().tables().num_states(), 18);
    /// ```
    pub fn new(game: &G) -> Result<Self> {
        Self::with_options(game, CompileOptions::default())
    }

    /// As [`new`](Self::new), with explicit options.
    ///
    /// # Errors
    /// As [`new`](Self::new).
    ///
    /// # Example
    /// ```
    /// use cirl::{Error, domains::ChefWorld, game::{CompileOptions, CompiledGame}};
    /// let e = CompiledGame::with_options(&ChefWorld::paper(), CompileOptions { max_states: 5 });
    /// assert_eq!(e.unwrap_err(), Error::TooManyStates { limit: 5 });
    /// ```
    pub fn with_options(game: &G, options: CompileOptions) -> Result<Self> {
        let discount = game.discount();
        prob::check_discount_horizon(discount, game.horizon())?;

        let objectives = game.objectives();
        if objectives.is_empty() {
            return Err(Error::EmptySet { what: "objectives", context: None });
        }
        check_distinct("objective", &objectives)?;
        let nt = objectives.len();

        let s0 = game.initial_state();
        let mut states = vec![s0.clone()];
        let mut index = HashMap::from([(s0, 0usize)]);
        let mut terminal = Vec::new();
        let mut human_actions = Vec::new();
        let mut robot_actions = Vec::new();
        let mut n_human = Vec::new();
        let mut n_robot = Vec::new();
        let mut pair_offset = vec![0usize];
        let mut rewards = Vec::new();
        let mut trans_offset = vec![0usize];
        let mut trans_next = Vec::new();
        let mut trans_prob = Vec::new();

        let mut i = 0;
        while i < states.len() {
            let s = states[i].clone();
            let ctx = || format!("state {s:?}");
            let is_terminal = game.is_terminal(&s);
            let (hs, rs) = if is_terminal {
                (Vec::new(), Vec::new())
            } else {
                let hs = game.human_actions(&s);
                let rs = game.robot_actions(&s);
                if hs.is_empty() {
                    return Err(Error::EmptySet { what: "human actions", context: Some(ctx()) });
                }
                if rs.is_empty() {
                    return Err(Error::EmptySet { what: "robot actions", context: Some(ctx()) });
                }
                check_distinct("human action", &hs)?;
                check_distinct("robot action", &rs)?;
                (hs, rs)
            };
            for ar in &rs {
                for ah in &hs {
                    for th in &objectives {
                        let value = game.reward(&s, ah, ar, th);
                        if !value.is_finite() {
                            return Err(Error::NonFiniteReward {
                                state: format!("{s:?}"),
                                human_action: format!("{ah:?}"),
                                robot_action: format!("{ar:?}"),
                                objective: format!("{th:?}"),
                                value,
                            });
                        }
                        rewards.push(value);
                    }
                    let support = game.transition(&s, ah, ar);
                    let tctx = || format!("state {s:?}, human {ah:?}, robot {ar:?}");
                    let probs: Vec<f64> = support.iter().map(|(_, p)| *p).collect();
                    prob::check_distribution("transition", Some(&tctx), &probs)?;
                    let start = trans_next.len();
                    for (next, p) in support {
                        if p == 0.0 {
                            continue;
                        }
                        let j = match index.entry(next) {
                            Entry::Occupied(e) => *e.get(),
                            Entry::Vacant(e) => {
                                if states.len() >= options.max_states {
                                    return Err(Error::TooManyStates { limit: options.max_states });
                                }
                                states.push(e.key().clone());
                                e.insert(states.len() - 1);
                                states.len() - 1
                            }
                        };
                        // Repeated successors are summed.
                        match trans_next[start..].iter().position(|&k| k == j) {
                            Some(k) => trans_prob[start + k] += p,
                            None => {
                                trans_next.push(j);
                                trans_prob.push(p);
                            }
                        }
                    }
                    trans_offset.push(trans_next.len());
                }
            }
            terminal.push(is_terminal);
            n_human.push(hs.len());
            n_robot.push(rs.len());
            pair_offset.push(pair_offset[i] + hs.len() * rs.len());
            human_actions.push(hs);
            robot_actions.push(rs);
            i += 1;
        }

        let mut tables = Tables {
            num_objectives: nt,
            terminal,
            n_human,
            n_robot,
            pair_offset,
            rewards,
            trans_offset,
            trans_next,
            trans_prob,
            initial: 0,
            prior: Vec::new(),
            discount,
            horizon: game.horizon(),
        };
        tables.set_prior(game.prior())?;
        Ok(Self { tables, states, index, objectives, human_actions, robot_actions })
    }

    /// The dense tables.
    ///
    /// # Example
    /// See [`CompiledGame`], whose example uses it.
    pub fn tables(&self) -> &Tables {
        &self.tables
    }

    /// The same game with another prior `b0`.
    ///
    /// # Errors
    /// [`Error::LengthMismatch`], [`Error::InvalidProbability`], [`Error::NotADistribution`]
    /// or [`Error::EmptySet`] if `prior` is not a distribution over Θ.
    ///
    /// # Example
    /// ```
    /// use cirl::{domains::ChefWorld, game::CompiledGame};
    /// let g = CompiledGame::new(&ChefWorld::paper()).unwrap();
    /// let g = g.with_prior(vec![0.2, 0.8]).unwrap();
    /// assert_eq!(g.tables().prior(), &[0.2, 0.8]);
    /// assert!(g.with_prior(vec![0.5, 0.6]).is_err());
    /// ```
    pub fn with_prior(&self, prior: Vec<f64>) -> Result<Self> {
        let mut out = self.clone();
        out.tables.set_prior(prior)?;
        Ok(out)
    }

    /// The same game with another horizon.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a horizon of 0; [`Error::MissingHorizon`] for `None`
    /// when γ = 1.
    ///
    /// # Example
    /// ```
    /// use cirl::{domains::ChefWorld, game::CompiledGame};
    /// let g = CompiledGame::new(&ChefWorld::paper()).unwrap().with_horizon(Some(3)).unwrap();
    /// assert_eq!(g.tables().horizon(), Some(3));
    /// ```
    pub fn with_horizon(&self, horizon: Option<usize>) -> Result<Self> {
        let mut out = self.clone();
        out.tables.set_horizon(horizon)?;
        Ok(out)
    }

    /// The state with index `s`.
    ///
    /// # Example
    /// See [`CompiledGame`], whose example uses it.
    pub fn state(&self, s: usize) -> &G::State {
        &self.states[s]
    }
    /// The index of `state`, if it is reachable.
    ///
    /// # Example
    /// See [`CompiledGame`], whose example uses it.
    pub fn state_index(&self, state: &G::State) -> Option<usize> {
        self.index.get(state).copied()
    }
    /// The objectives Θ in order.
    ///
    /// # Example
    /// See [`CompiledGame`], whose example uses it.
    pub fn objectives(&self) -> &[G::Objective] {
        &self.objectives
    }
    /// The index of `objective`, if it is in Θ.
    ///
    /// # Example
    /// See [`CompiledGame`], whose example uses it.
    pub fn objective_index(&self, objective: &G::Objective) -> Option<usize> {
        self.objectives.iter().position(|o| o == objective)
    }
    /// `A_H(s)` in order.
    ///
    /// # Example
    /// See [`CompiledGame`], whose example uses it.
    pub fn human_actions(&self, s: usize) -> &[G::HumanAction] {
        &self.human_actions[s]
    }
    /// `A_R(s)` in order.
    ///
    /// # Example
    /// See [`CompiledGame`], whose example uses it.
    pub fn robot_actions(&self, s: usize) -> &[G::RobotAction] {
        &self.robot_actions[s]
    }
}

fn check_distinct<T: PartialEq + std::fmt::Debug>(what: &'static str, items: &[T]) -> Result<()> {
    for (i, a) in items.iter().enumerate() {
        if items[..i].contains(a) {
            return Err(Error::DuplicateLabel { what, label: format!("{a:?}") });
        }
    }
    Ok(())
}

#[cfg(test)]
#[allow(clippy::float_cmp)] // exact dyadic values
mod tests {
    use super::*;

    /// A coin: from 0 the pair leads to 1 or 2; listed with a zero-probability entry and
    /// a repeated successor.
    struct Coin;
    impl CirlGame for Coin {
        type State = u8;
        type HumanAction = ();
        type RobotAction = ();
        type Objective = ();
        fn initial_state(&self) -> u8 {
            0
        }
        fn objectives(&self) -> Vec<()> {
            vec![()]
        }
        fn prior(&self) -> Vec<f64> {
            vec![1.0]
        }
        fn human_actions(&self, _: &u8) -> Vec<()> {
            vec![()]
        }
        fn robot_actions(&self, _: &u8) -> Vec<()> {
            vec![()]
        }
        fn transition(&self, s: &u8, _: &(), _: &()) -> Vec<(u8, f64)> {
            match s {
                0 => vec![(2, 0.25), (9, 0.0), (1, 0.5), (2, 0.25)],
                _ => vec![(*s, 1.0)],
            }
        }
        fn reward(&self, s: &u8, _: &(), _: &(), _: &()) -> f64 {
            f64::from(*s)
        }
        fn is_terminal(&self, s: &u8) -> bool {
            *s == 2
        }
        fn discount(&self) -> f64 {
            0.9
        }
        fn horizon(&self) -> Option<usize> {
            None
        }
    }

    #[test]
    fn compiles_in_breadth_first_order() {
        let g = CompiledGame::new(&Coin).unwrap();
        let t = g.tables();
        // s0 first, then successors in order of first appearance; 9 has probability 0.
        assert_eq!((g.state(0), g.state(1), g.state(2)), (&0, &2, &1));
        assert_eq!(t.num_states(), 3);
        assert_eq!(g.state_index(&9), None);
        let (next, p) = t.transition(0, crate::game::ActionPair { robot: 0, human: 0 });
        assert_eq!(next, &[1, 2]);
        assert!((p[0] - 0.5).abs() < 1e-15 && (p[1] - 0.5).abs() < 1e-15);
        assert!(t.is_terminal(1));
        assert_eq!((t.num_human_actions(1), t.num_robot_actions(1)), (0, 0));
        assert_eq!(t.reward(2, crate::game::ActionPair { robot: 0, human: 0 }), &[1.0]);
        assert_eq!(t.horizon(), None);
    }
}
