//! `cirl._cirl`, the extension module behind the Python package `cirl`: the crate's games,
//! human models and solvers, with numpy results and the `cirl.errors` exceptions. The
//! Python package (`cirl/`) re-exports it with the result types and the exceptions.

#![forbid(unsafe_code)]
// The bindings' functions take Python's arguments one by one, as their signatures list
// them (and the helpers behind them pass them on).
#![allow(clippy::too_many_arguments)]

mod env;
mod equilibria;
mod errors;
mod fit;
mod game;
mod generative;
mod given;
mod solve;

use pyo3::prelude::*;

/// The extension module.
#[pymodule]
fn _cirl(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<game::Game>()?;
    m.add_class::<generative::GenerativeGame>()?;
    m.add_class::<solve::Human>()?;
    m.add_class::<solve::Solution>()?;
    m.add_class::<solve::PomcpRobot>()?;
    m.add_class::<env::VecEnv>()?;
    m.add_function(wrap_pyfunction!(solve::solve, m)?)?;
    m.add_function(wrap_pyfunction!(env::evaluate_table, m)?)?;
    m.add_function(wrap_pyfunction!(equilibria::equilibria, m)?)?;
    m.add_function(wrap_pyfunction!(fit::fit_beta, m)?)?;
    m.add_function(wrap_pyfunction!(game::_restore_game, m)?)?;
    m.add_function(wrap_pyfunction!(solve::_restore_solution, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
