//! The library behind the `cirl` command-line tool: the game file format, the game
//! specifications (files and built-ins), and the commands' building blocks.

pub mod format;
pub mod plot;
pub mod run;
pub mod spec;
pub mod sweep;
