//! Games, human models and solvers described as data (feature `spec`): what the `cirl`
//! tool and the Python bindings share, so that both front ends are thin layers over it.
//!
//! - [`file`](mod@file): the `cirl-game/2` game file format (JSON; `cirl-game/1` files still
//!   read), loaded with errors that name the file, the JSON path and the line, and written
//!   from any tabular game;
//! - [`game`]: the built-in games as a typed serde spec, [`BuiltIn`];
//! - [`solve`]: the human models, solvers and simulated humans by name, and the solver
//!   settings, with one entry point that solves a game from them.
//!
//! Every error is a [`SpecError`]: the library's [`Error`](crate::Error), a game file's
//! [`FileError`], or a name, key or value of a spec that is not one.
//!
//! ```
//! use cirl::spec::{BuiltIn, solve::{self, Beta, ModelKind, SolverKind, SolverOptions}};
//!
//! let game = BuiltIn::named("table1")?.compile()?;
//! let human = solve::human(ModelKind::Pedagogic, &Beta::Boltzmann(5.0), 0.95)?;
//! let options = SolverOptions::new(SolverKind::Tree);
//! let summary = solve::solve(&game, human, &options, &mut ())?;
//! assert!((summary.expected - 0.9727).abs() < 5e-5);
//! # Ok::<(), cirl::spec::SpecError>(())
//! ```

use std::fmt;

pub mod file;
pub mod game;
pub mod solve;

pub use file::FileError;
pub use game::BuiltIn;

/// A setting that only some solvers read.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Setting {
    /// The exact solver's memo rule ([`solve::SolverOptions::memo_belief`]).
    MemoBelief,
    /// The equilibrium selection ([`solve::SolverOptions::selection`]).
    Selection,
}

impl Setting {
    /// The solvers that read the setting.
    pub fn solvers(self) -> &'static [solve::SolverKind] {
        match self {
            Setting::MemoBelief => &[solve::SolverKind::Tree],
            Setting::Selection => &[solve::SolverKind::Tree, solve::SolverKind::Grid],
        }
    }
}

impl fmt::Display for Setting {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Setting::MemoBelief => "the memo belief",
            Setting::Selection => "the equilibrium selection",
        })
    }
}

/// What is wrong with a spec: a game file, a built-in game's keys, a name or a value.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SpecError {
    /// The library's error (a parameter out of range, an invalid game, a solver's error).
    #[error(transparent)]
    Cirl(#[from] crate::Error),
    /// A game file's error.
    #[error(transparent)]
    File(#[from] FileError),
    /// A name that is not one of its kind's (a solver, a human model, a built-in game, …).
    #[error("unknown {what} {name:?}: expected {}", expected.join(", "))]
    UnknownName {
        /// What the name names, for instance `solver`.
        what: &'static str,
        /// The name given.
        name: String,
        /// The names there are.
        expected: Vec<&'static str>,
    },
    /// A key a built-in game does not take.
    #[error("{game}: unknown key {key:?} (keys: {})", keys.join(", "))]
    UnknownKey {
        /// The built-in game, as it was named.
        game: String,
        /// The key given.
        key: String,
        /// The keys the game takes.
        keys: Vec<&'static str>,
    },
    /// A value written as text that does not read as its kind.
    #[error("invalid {what} {text:?}: expected {expected}")]
    InvalidValue {
        /// What the value is, for instance `horizon`.
        what: String,
        /// The text given.
        text: String,
        /// What was expected, for instance `a finite number`.
        expected: &'static str,
    },
    /// A setting given to a solver that does not read it.
    #[error("{setting} applies to the {} solver only, not {solver}",
        setting.solvers().iter().map(ToString::to_string).collect::<Vec<_>>().join(" and "))]
    NotApplicable {
        /// The setting.
        setting: Setting,
        /// The solver it was given to.
        solver: solve::SolverKind,
    },
    /// A pedagogic simulated human without the equilibrium it plays (a caller's mistake).
    #[error("the pedagogic simulated human needs its equilibrium")]
    MissingEquilibrium,
}

impl SpecError {
    /// Whether the error is about the input (a spec, a file, a parameter), not a failure of
    /// the computation: everything but a value that overflowed, a fixed point that did not
    /// converge under strict options, and a caller's [`SpecError::MissingEquilibrium`].
    pub fn is_input(&self) -> bool {
        use crate::Error as E;
        !matches!(self, SpecError::Cirl(E::NonFinite { .. } | E::NotConverged { .. }) | SpecError::MissingEquilibrium)
    }
}
