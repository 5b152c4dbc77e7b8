//! The suite of `docs/suite.md` from Rust: every game solved by the exact solver and by a
//! POMCP robot, for the literal and pedagogic humans at β = 5 (what `cirl suite` prints).
//!
//! Run: `cargo run --release -p cirl-cli --example suite [-- SIMULATIONS]` (default 2000).

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let simulations = std::env::args().nth(1).map_or(Ok(2000), |s| s.parse())?;
    let rows = cirl_cli::suite::run(simulations, 0, |_| {}).map_err(|e| e.to_string())?;
    print!("{}", cirl_cli::suite::table(&rows));
    // Every exact value has a second method that agrees with it.
    assert!(rows.iter().filter_map(|r| r.check).all(|c| c.abs() < 1e-9));
    Ok(())
}
