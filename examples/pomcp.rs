//! POMCP against the exact value: the estimates by budget on count ChefWorld with recipes
//! (2,0,2) and (0,2,1), cap 6, γ = 0.95, horizon 2, rational human (docs/performance.md),
//! and a closed-loop check on Table 1 with a replanning POMCP robot.
//!
//! Run: `cargo run --release --example pomcp`

use cirl::eval::{closed_loop, humans, seeded};
use cirl::prelude::*;
use cirl::solver::{Budget, Pomcp, PomcpRobot};

fn main() -> Result<()> {
    let w = CountChefWorld::new(3, 6, vec![vec![2, 0, 2], vec![0, 2, 1]], 2)?.with_discount(0.95, Some(2))?;
    let game = CompiledGame::new(&w)?;
    let rational = HumanModel::pedagogic(Rational);
    let exact = ExactSolver::new(rational.clone()).solve(&game)?.expected_value();
    println!("count ChefWorld (2,0,2) (0,2,1), cap 6, γ = 0.95, horizon 2, rational: exact {exact:.4}");
    println!("{:>12}  {:>8} {:>8} {:>8}  all within 0.5 %", "simulations", "min", "max", "worst %");
    for n in [1_000u64, 5_000, 10_000, 20_000, 50_000] {
        let est: Vec<f64> = (0..8)
            .map(|seed| {
                let p = Pomcp::new(rational.clone()).with_budget(Budget::Simulations(n))?.with_seed(seed);
                Ok(p.search_game(&game)?.value)
            })
            .collect::<Result<_>>()?;
        let (lo, hi) = est.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| (a.min(x), b.max(x)));
        let worst = est.iter().map(|x| (x - exact).abs() / exact * 100.0).fold(0.0, f64::max);
        println!("{n:>12}  {lo:>8.4} {hi:>8.4} {worst:>8.2}  {}", worst < 0.5);
    }

    // Closed loop on Table 1: a POMCP robot replanning every turn, against the pedagogic
    // human of the exact equilibrium.
    let game = CompiledGame::new(&CountChefWorld::table1())?;
    let beta = Boltzmann::new(5.0)?;
    let lit = LiteralHuman::new(game.tables(), &beta)?;
    let cirl = ExactSolver::new(HumanModel::pedagogic(beta)).solve(&game)?;
    let mut human = humans::Equilibrium::new(&cirl, lit);
    let planner =
        Pomcp::new(HumanModel::pedagogic(beta)).with_exploration(0.5)?.with_budget(Budget::Simulations(20_000))?;
    let mut rng = seeded(0);
    let episodes = 200;
    let mut returns = Vec::with_capacity(episodes);
    for i in 0..episodes {
        let recipe = &game.objectives()[i % game.objectives().len()]; // the uniform prior, stratified
        let mut robot = PomcpRobot::new(planner.clone(), i as u64);
        returns.push(closed_loop(&game, &mut robot, &mut human, recipe, None, &mut rng)?.discounted_return);
    }
    let mean = returns.iter().sum::<f64>() / episodes as f64;
    let var = returns.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (episodes - 1) as f64;
    println!(
        "\nTable 1, β = 5: a replanning POMCP robot (20 000 simulations per turn) earns {mean:.3} ± {:.3} \
         (standard error, {episodes} episodes); the exact equilibrium value is {:.4}.",
        (var / episodes as f64).sqrt(),
        cirl.expected_value()
    );
    Ok(())
}
