//! Equilibrium enumeration (paper §4): the distinct fixed points of eq. 4 at the root of
//! the button game, how informative each is, and which one each selection picks.
//!
//! Run: `cargo run --release --example equilibria`
//!
//! Without a salience bonus the two separating conventions (blue means blue, and the
//! crossed one) are worth the same, and the babbling equilibrium is worth 1/2. The
//! default payoff-dominant selection starts from the literal policy, which is uniform
//! here, and stays babbling. The enumerated selection finds both conventions and, as they
//! tie, keeps the first found: the crossed one (convention 1), an arbitrary choice. A
//! bonus of 0.01 for pressing the button of her colour removes the babbling equilibrium
//! and makes the focal convention the one selected.

use cirl::prelude::*;

fn starts(starts: &[Start]) -> String {
    let mut kinds = [0usize; 4];
    for s in starts {
        kinds[match s {
            Start::Literal => 0,
            Start::Uniform => 1,
            Start::Convention(_) => 2,
            _ => 3,
        }] += 1;
    }
    let names = ["literal", "uniform", "convention", "random"];
    let parts: Vec<String> =
        kinds.iter().zip(names).filter(|(n, _)| **n > 0).map(|(n, name)| format!("{n} {name}")).collect();
    parts.join(", ")
}

fn main() -> Result<()> {
    let beta = Boltzmann::new(5.0)?;
    let enumeration = Enumeration::default();
    println!(
        "The §4 button game, β = 5: root equilibria from {} random starts, every convention,",
        enumeration.random_starts()
    );
    println!("and the literal and uniform policies, merged within {:e}.\n", enumeration.tolerance());
    for salience in [0.0, 0.01] {
        let game = CompiledGame::new(&Buttons::new(salience)?)?;
        let solver = ExactSolver::new(HumanModel::pedagogic(beta));
        let root = solver.root_equilibria(&game, &enumeration)?;
        println!("salience {salience}:");
        println!(
            "  {:<4} {:>12} {:>12} {:>8} {:>8} {:>9} {:>11}  starts reaching it",
            "", "P(blue|blue)", "P(blue|red)", "V(blue)", "V(red)", "expected", "I(θ;a) bits"
        );
        let found = &root[0];
        for (i, e) in found.equilibria.iter().enumerate() {
            println!(
                "  #{i:<3} {:>12.4} {:>12.4} {:>8.4} {:>8.4} {:>9.4} {:>11.4}  {:?}; {}",
                e.policy[(0, 0)],
                e.policy[(0, 1)],
                e.value[0],
                e.value[1],
                e.expected,
                e.information,
                e.signalling,
                starts(&e.starts)
            );
        }
        if !found.nonconverged.is_empty() {
            println!("  runs that did not converge: {}", starts(&found.nonconverged));
        }
        for selection in [Selection::PayoffDominant, Selection::Enumerated] {
            let sol = ExactSolver::new(HumanModel::pedagogic(beta))
                .with_selection(selection)?
                .solve(&game, Run::default())?;
            let node = sol.node(sol.root().ok_or(Error::EmptySet { what: "root", context: None })?)?;
            let ep = most_likely_episode(&game, &sol, &Colour::Red)?;
            println!(
                "  {selection:?} selects: value {:.4}, P(blue|blue) {:.4}; her likeliest first action if she wants red: {}",
                sol.expected_value(),
                node.human_policy[(0, 0)],
                ep.steps[0].human_action
            );
        }
        println!();
    }
    Ok(())
}
