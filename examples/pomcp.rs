//! POMCP against the exact value: the estimates by budget on count ChefWorld with recipes
//! (2,0,2) and (0,2,1), cap 6, γ = 0.95, horizon 2, rational human (docs/performance.md),
//! a closed-loop check on Table 1 with a replanning POMCP robot, and POMCP on a game too
//! large to compile, read on demand (`GenerativeGame`).
//!
//! Run: `cargo run --release --example pomcp`

use cirl::prelude::*;

fn main() -> Result<()> {
    let w = CountChefWorld::new(3, 6, vec![vec![2, 0, 2], vec![0, 2, 1]], 2)?.with_discount(0.95, Some(2))?;
    let game = CompiledGame::new(&w)?;
    let rational = HumanModel::pedagogic(Rational);
    let exact = ExactSolver::new(rational.clone()).solve(&game, Run::default())?.expected_value();
    println!("count ChefWorld (2,0,2) (0,2,1), cap 6, γ = 0.95, horizon 2, rational: exact {exact:.4}");
    println!("{:>12}  {:>8} {:>8} {:>8}  all within 0.5 %", "simulations", "min", "max", "worst %");
    for n in [1_000u64, 5_000, 10_000, 20_000, 50_000] {
        let est: Vec<f64> = (0..8)
            .map(|seed| {
                let p = Pomcp::new(rational.clone()).with_budget(Budget::Simulations(n))?.with_seed(seed);
                Ok(p.search(&game, 0, game.tables().initial_state(), game.tables().prior(), Run::default())?.value)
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
    let cirl = ExactSolver::new(HumanModel::pedagogic(beta)).solve(&game, Run::default())?;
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

/// POMCP on games read on demand: what a 10,000-simulation search reads (states
/// discovered, states whose actions it read, action pairs whose rewards and transition it
/// read) against what the subgame below the root compiles (docs/performance.md). The games:
/// the authors' 16,808-state count ChefWorld at horizon 2, and 8 ingredients with up to 20
/// of each (21^8 ≈ 3.8·10^10 states, too many to compile) at horizons 2, 4 and 6.
fn generative() -> Result<()> {
    let planner = Pomcp::new(HumanModel::pedagogic(Boltzmann::new(5.0)?))
        .with_rollout(Rollout::Uniform)
        .with_literal_prior(0.0)?
        .with_budget(Budget::Simulations(10_000))?;
    let authors = vec![vec![0, 0, 2, 2, 0], vec![0, 2, 0, 2, 0]];
    let big = vec![vec![2, 0, 2, 0, 1, 0, 0, 3], vec![0, 2, 1, 0, 0, 4, 1, 0]];
    let games = [
        ("16,808 states, horizon 2", CountChefWorld::new(5, 6, authors, 2)?.with_discount(0.95, Some(2))?),
        ("21^8 states, horizon 2", CountChefWorld::new(8, 20, big.clone(), 2)?.with_discount(1.0, Some(2))?),
        ("21^8 states, horizon 4", CountChefWorld::new(8, 20, big.clone(), 2)?.with_discount(1.0, Some(4))?),
        ("21^8 states, horizon 6", CountChefWorld::new(8, 20, big, 2)?.with_discount(1.0, Some(6))?),
    ];
    println!("\nGenerative POMCP (10 000 simulations, β = 5, uniform rollout) against the local game:");
    println!(
        "{:<26} {:>10} {:>9} {:>10}   {:>8} {:>9} {:>10}  search's action",
        "game", "discovered", "expanded", "pairs read", "local", "expanded", "pairs"
    );
    for (name, w) in games {
        let mut game = GenerativeGame::new(&w)?;
        let (root, b0) = (game.initial_state(), game.prior().clone());
        let search = planner.search(&mut game, 0, root, &b0, Run::default())?;
        let action = *game.robot_action(root, search.robot_action)?;
        let local = game.subgame(root, 0)?;
        let t = local.tables();
        let (mut expanded, mut pairs) = (0, 0);
        for s in t.states() {
            if !t.is_terminal(s)? {
                expanded += 1;
                pairs += t.num_robot_actions(s)? * t.num_human_actions(s)?;
            }
        }
        println!(
            "{name:<26} {:>10} {:>9} {:>10}   {:>8} {expanded:>9} {pairs:>10}  {action:?} ({:.3})",
            game.num_states(),
            game.num_expanded(),
            game.num_pairs_read(),
            t.num_states(),
            search.value
        );
    }
    Ok(())
}
