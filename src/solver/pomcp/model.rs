//! The search's reads of a [`Model`], on the bare indices of its tree.

use crate::error::Result;
use crate::game::{ActionPair, HumanActionId, Model, ObjectiveId, RobotActionId, StateId};

/// A [`Model`] read on the indices the search tree stores.
pub(super) trait Reader: Model {
    #[inline]
    fn terminal_at(&self, s: usize) -> Result<bool> {
        self.is_terminal(StateId::new(s))
    }
    /// `|A_R(s)|` of an expanded state.
    #[inline]
    fn nr(&self, s: usize) -> Result<usize> {
        Ok(self.num_actions(StateId::new(s))?.0)
    }
    /// `|A_H(s)|` of an expanded state.
    #[inline]
    fn nh(&self, s: usize) -> Result<usize> {
        Ok(self.num_actions(StateId::new(s))?.1)
    }
    #[inline]
    fn expand_at(&mut self, s: usize) -> Result<(usize, usize)> {
        self.expand(StateId::new(s))
    }
    /// Plays `(s, a_R = r, a_H = h)`: reads the pair, draws the next state from `rng` (the
    /// listed transition with one uniform draw, else the model's sampler) and returns it
    /// with the reward for θ.
    #[inline]
    fn step(&mut self, s: usize, r: usize, h: usize, theta: usize, rng: &mut rand_pcg::Pcg64) -> Result<(f64, usize)> {
        let (s, pair) = (StateId::new(s), ActionPair::new(RobotActionId::new(r), HumanActionId::new(h)));
        self.read(s, pair)?;
        let next = match self.transition(s, pair)? {
            Some((next, p)) => next[crate::game::draw_next(next, p, rng)?],
            None => self.sample_next(s, pair, rng)?,
        };
        Ok((self.reward(s, pair, ObjectiveId::new(theta))?, next.index()))
    }
}

impl<M: Model + ?Sized> Reader for M {}
