//! POMCP against the exact value: the estimates by budget on count ChefWorld with recipes
//! (2,0,2) and (0,2,1), cap 6, γ = 0.95, horizon 2, rational human (docs/performance.md),
//! and a closed-loop check on Table 1 with a replanning POMCP robot.
//!
//! Run: `cargo run --release --example pomcp`

use cirl::eval::{PomcpRobot, SimulatedHuman, closed_loop};
use cirl::prelude::*;
use cirl::solver::{Budget, Pomcp};
use rand::SeedableRng;
use rand::rngs::StdRng;

fn main() -> Result<()> {
    let w = CountChefWorld::new(3, 6, vec![vec![2, 0, 2], vec![0, 2, 1]], 2)?.with_discount(0.95, Some(2))?;
    let game = CompiledGame::new(&w)?;
    let t = game.tables();
    let r = Rationality::rational();
    let exact = ExactSolver::pedagogic(r).solve(&game)?.expected_value();
    println!("count ChefWorld (2,0,2) (0,2,1), cap 6, γ = 0.95, horizon 2, rational: exact {exact:.4}");
    println!("{:>12}  {:>8} {:>8} {:>8}  all within 0.5 %", "simulations", "min", "max", "worst %");
    for n in [1_000u64, 5_000, 10_000, 20_000, 50_000] {
        let est: Vec<f64> = (0..8)
            .map(|seed| {
                let p = Pomcp::pedagogic(r).with_budget(Budget::Simulations(n))?.with_seed(seed);
                Ok(p.search(t, 0, t.initial_state(), t.prior())?.value)
            })
            .collect::<Result<_>>()?;
        let (lo, hi) = est.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| (a.min(x), b.max(x)));
        let worst = est.iter().map(|x| (x - exact).abs() / exact * 100.0).fold(0.0, f64::max);
        println!("{n:>12}  {lo:>8.4} {hi:>8.4} {worst:>8.2}  {}", worst < 0.5);
    }

    // Closed loop on Table 1: a POMCP robot replanning every turn, against the pedagogic
    // human of the exact equilibrium.
    let game = CompiledGame::new(&CountChefWorld::table1())?;
    let t = game.tables();
    let beta = Rationality::boltzmann(5.0)?;
    let lit = LiteralHuman::new(t, beta)?;
    let cirl = ExactSolver::pedagogic(beta).solve(&game)?;
    let human = SimulatedHuman::Equilibrium { solution: &cirl, literal: &lit };
    let planner = Pomcp::pedagogic(beta).with_exploration(0.5)?.with_budget(Budget::Simulations(20_000))?;
    let mut rng = StdRng::seed_from_u64(0);
    let episodes = 200;
    let mut returns = Vec::with_capacity(episodes);
    for i in 0..episodes {
        let theta = i % t.num_objectives(); // the uniform prior, stratified
        let mut robot = PomcpRobot::new(planner.clone(), i as u64, t.prior());
        returns.push(closed_loop(t, &mut robot, &human, theta, None, &mut rng)?.discounted_return);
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
