//! The library behind the `cirl` command-line tool: its GAME arguments and errors, sweeps
//! and plots. The game file format, the built-in games and the solver and human specs are
//! `cirl::spec`'s.

pub mod equilibria;
pub mod plot;
pub mod spec;
pub mod suite;
pub mod sweep;
