//! POMCP against the exact value: the estimates by budget on count ChefWorld with recipes
//! (2,0,2) and (0,2,1), cap 6, γ = 0.95, horizon 2, rational human (docs/performance.md),
//! a closed-loop check on Table 1 with a replanning POMCP robot, and POMCP on a game too
//! large to compile, read on demand (`GenerativeGame`).
//!
//! Run: `cargo run --release --example pomcp`

use cirl::eval::{closed_loop, humans, seeded};
use cirl::game::GenerativeGame;
use cirl::prelude::*;
use cirl::solver::{Budget, Pomcp, PomcpRobot, Rollout};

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
    generative()
}

/// Count ChefWorld with 8 ingredients and up to 20 of each (21^8 ≈ 3.8·10^10 states) at
/// horizon 3: a search that reads only what it reaches.
fn generative() -> Result<()> {
    let recipes = vec![vec![1, 0, 1, 0, 0, 0, 0, 1], vec![0, 1, 0, 0, 1, 0, 1, 0]];
    let big = CountChefWorld::new(8, 20, recipes.clone(), 3)?;
    let mut game = GenerativeGame::new(&big)?;
    let planner = Pomcp::new(HumanModel::pedagogic(Boltzmann::new(5.0)?))
        .with_rollout(Rollout::Uniform)
        .with_literal_prior(0.0)?
        .with_budget(Budget::Simulations(10_000))?;
    let (s0, b0) = (big.initial_state(), game.prior().clone());
    let search = planner.search_generative(&mut game, 0, &s0, &b0)?;
    let root = game.state_id(&s0).expect("the root is discovered");
    println!(
        "
21^8-state count ChefWorld, horizon 3: the search picks {:?} (mean return {:.3} ± {:.3}), \
         reading {} states' actions and {} action pairs ({} states discovered).",
        game.robot_action(root, search.robot_action)?,
        search.value,
        search.std_error.unwrap_or(f64::NAN),
        game.num_expanded(),
        game.num_pairs_read(),
        game.num_states()
    );
    Ok(())
}
