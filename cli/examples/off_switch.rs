//! The off-switch game's incentive to wait against β (Hadfield-Menell et al., IJCAI 2017,
//! §4): `Δ(β) = Q(wait) − max(Q(act), Q(switch off))` from the exact solver's root decision,
//! for three priors over `U ∈ {−1, 0.5, 1}`, with the rational limit `E[max(U, 0)] −
//! max(E[U], 0)` printed beside.
//!
//! Run: `cargo run --release -p cirl-cli --example off_switch [-- out.svg]` (default
//! `docs/figures/off-switch-incentive.svg`).

use cirl::domains::OffSwitch;
use cirl::human::{Boltzmann, ChoiceRule, HumanModel, Rational};
use cirl::prelude::*;
use cirl_cli::plot::{self, Series};
use plotters::prelude::SeriesLabelPosition;

/// `Δ` for the literal human of `rule` (one turn: the pedagogic human is the same).
fn incentive(world: &OffSwitch, rule: impl ChoiceRule + 'static) -> cirl::Result<f64> {
    let game = CompiledGame::new(world)?;
    let sol = ExactSolver::new(HumanModel::literal(rule)).solve(&game, Run::default())?;
    let t = game.tables();
    let q: Vec<f64> = sol.decide(0, t.initial_state(), t.prior())?.robot_values.into_iter().flatten().collect();
    // The robot's actions in order: wait, act, switch off.
    Ok(q[0] - q[1].max(q[2]))
}

fn main() -> std::result::Result<(), Box<dyn std::error::Error>> {
    let out = std::env::args().nth(1).unwrap_or_else(|| "docs/figures/off-switch-incentive.svg".into());
    let utilities = vec![-1.0, 0.5, 1.0];
    let priors = [
        ("uniform: E[U] = 0.17", vec![1.0 / 3.0; 3]),
        ("P(U=-1) = 0.6: E[U] = -0.30", vec![0.6, 0.2, 0.2]),
        ("P(U=1) = 0.6: E[U] = 0.65", vec![0.1, 0.3, 0.6]),
    ];
    let betas: Vec<f64> = (0..=32).map(|i| 10f64.powf(-2.0 + f64::from(i) / 8.0)).collect();
    println!("The off-switch game, U in {{-1, 0.5, 1}}: the incentive to wait against beta");
    println!("  {:<30} {:>9} {:>9} {:>9} {:>9}", "prior", "β = 0.01", "β = 1", "β = 100", "rational");
    let mut series = Vec::new();
    for (i, (label, prior)) in priors.iter().enumerate() {
        let world = OffSwitch::new(utilities.clone(), prior.clone())?;
        let mut points = Vec::new();
        for &b in &betas {
            points.push((b.log10(), incentive(&world, Boltzmann::new(b)?)?));
        }
        let at = |b: f64| incentive(&world, Boltzmann::new(b)?);
        println!(
            "  {label:<30} {:>9.4} {:>9.4} {:>9.4} {:>9.4}",
            at(0.01)?,
            at(1.0)?,
            at(100.0)?,
            incentive(&world, Rational)?
        );
        series.push(Series { label: (*label).to_string(), points, dashed: false, color: i });
    }
    let ticks: Vec<(f64, String)> =
        [-2, -1, 0, 1, 2].iter().map(|&e| (f64::from(e), format!("{}", 10f64.powi(e)))).collect();
    plot::lines(
        &out,
        "The off-switch game: the incentive to wait",
        "β (log scale)",
        "Q(wait) − max(Q(act), Q(off))",
        &series,
        &ticks,
        None,
        None,
        SeriesLabelPosition::LowerRight,
    )
    .map_err(|e| e.to_string())?;
    println!("wrote {out}");
    Ok(())
}
