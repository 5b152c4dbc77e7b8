//! Prints the coffee bar's most likely episodes under the pedagogic solution.

use cirl::prelude::*;
use cirl_downstream::{CoffeeBar, Drink, solve_both};

fn main() -> cirl::Result<()> {
    let game = CompiledGame::new(&CoffeeBar { salience: 0.01 })?;
    let (cirl, irl) = solve_both(&game, 5.0)?;
    println!("pedagogic value {:.4}, literal value {:.4}", cirl.expected_value(), irl.expected_value());
    for drink in [Drink::Espresso, Drink::Latte, Drink::Tea] {
        println!("\n{}", most_likely_episode(&game, &cirl, &drink)?);
    }
    Ok(())
}
