//! What a search reads the game from: the compiled [`Tables`] or a [`GenerativeGame`].

use crate::error::Result;
use crate::game::{CirlGame, GenerativeGame, StateId, Tables};
use crate::limits::Limits;

/// What a search reads the game from: compiled [`Tables`], or a [`GenerativeGame`] that
/// reads each state and pair from the user's game the first time the search needs it.
/// The accessors take valid indices: of an expanded state, and of a read pair for
/// [`trans`](Self::trans) and [`reward_at`](Self::reward_at).
pub(crate) trait Model {
    fn num_objectives(&self) -> usize;
    fn discount(&self) -> f64;
    fn horizon(&self) -> Option<usize>;
    fn limits(&self) -> &Limits;
    /// Whether a discovered state is terminal.
    fn terminal_at(&self, s: usize) -> bool;
    fn nr(&self, s: usize) -> usize;
    fn nh(&self, s: usize) -> usize;
    fn trans(&self, s: usize, r: usize, h: usize) -> (&[StateId], &[f64]);
    fn reward_at(&self, s: usize, r: usize, h: usize, th: usize) -> f64;
    /// Makes state `s`'s actions available (a no-op on compiled tables).
    fn expand(&mut self, s: usize) -> Result<()>;
    /// Makes the rewards and transition of pair `(s, r, h)` available (a no-op on compiled
    /// tables).
    fn read_pair(&mut self, s: usize, r: usize, h: usize) -> Result<()>;
    /// The compiled tables, for a custom rollout (`None` for a generative game).
    fn tables(&self) -> Option<&Tables>;
}

impl Model for &Tables {
    fn num_objectives(&self) -> usize {
        Tables::num_objectives(self)
    }
    fn discount(&self) -> f64 {
        Tables::discount(self)
    }
    fn horizon(&self) -> Option<usize> {
        Tables::horizon(self)
    }
    fn limits(&self) -> &Limits {
        Tables::limits(self)
    }
    #[inline]
    fn terminal_at(&self, s: usize) -> bool {
        Tables::terminal_at(self, s)
    }
    #[inline]
    fn nr(&self, s: usize) -> usize {
        Tables::nr(self, s)
    }
    #[inline]
    fn nh(&self, s: usize) -> usize {
        Tables::nh(self, s)
    }
    #[inline]
    fn trans(&self, s: usize, r: usize, h: usize) -> (&[StateId], &[f64]) {
        Tables::trans(self, s, r, h)
    }
    #[inline]
    fn reward_at(&self, s: usize, r: usize, h: usize, th: usize) -> f64 {
        Tables::reward_at(self, s, r, h, th)
    }
    #[inline]
    fn expand(&mut self, _: usize) -> Result<()> {
        Ok(())
    }
    #[inline]
    fn read_pair(&mut self, _: usize, _: usize, _: usize) -> Result<()> {
        Ok(())
    }
    fn tables(&self) -> Option<&Tables> {
        Some(self)
    }
}

impl<G: CirlGame> Model for &mut GenerativeGame<G> {
    fn num_objectives(&self) -> usize {
        GenerativeGame::num_objectives(self)
    }
    fn discount(&self) -> f64 {
        GenerativeGame::discount(self)
    }
    fn horizon(&self) -> Option<usize> {
        GenerativeGame::horizon(self)
    }
    fn limits(&self) -> &Limits {
        GenerativeGame::limits(self)
    }
    fn terminal_at(&self, s: usize) -> bool {
        GenerativeGame::terminal_at(self, s)
    }
    fn nr(&self, s: usize) -> usize {
        GenerativeGame::nr(self, s)
    }
    fn nh(&self, s: usize) -> usize {
        GenerativeGame::nh(self, s)
    }
    fn trans(&self, s: usize, r: usize, h: usize) -> (&[StateId], &[f64]) {
        GenerativeGame::trans(self, s, r, h)
    }
    fn reward_at(&self, s: usize, r: usize, h: usize, th: usize) -> f64 {
        GenerativeGame::reward_at(self, s, r, h, th)
    }
    fn expand(&mut self, s: usize) -> Result<()> {
        self.expand_index(s)
    }
    fn read_pair(&mut self, s: usize, r: usize, h: usize) -> Result<()> {
        GenerativeGame::read_pair(self, s, r, h)
    }
    fn tables(&self) -> Option<&Tables> {
        None
    }
}
