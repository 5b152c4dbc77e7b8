use std::sync::Arc;
use cirl::env::{Batch, VecEnv};
use cirl::eval::humans::Equilibrium;
use cirl::human::{Boltzmann, HumanModel, LiteralHuman};
use cirl::prelude::*;
fn main() {
    let game = cirl::spec::BuiltIn::named("chefworld").unwrap().compile().unwrap();
    let beta = Boltzmann::new(5.0).unwrap();
    let lit = LiteralHuman::new(game.tables(), &beta).unwrap();
    let tree = Arc::new(ExactSolver::new(HumanModel::pedagogic(beta)).solve(&game, Run::default()).unwrap());
    let mut env = VecEnv::new(&game, 1024, |_| -> Box<dyn cirl::eval::humans::SimulatedHuman<cirl::game::TabularGame> + Send> { Box::new(Equilibrium::shared(Arc::clone(&tree), lit.clone())) }, 1).unwrap();
    let (n, w) = (env.len(), env.robot_actions().len());
    let (mut states, mut turns, mut last, mut rewards) = (vec![0; n], vec![0; n], vec![0; n], vec![0.0; n]);
    let (mut terminated, mut truncated, mut masks) = (vec![false; n], vec![false; n], vec![false; n * w]);
    let mut batch = Batch { states: &mut states, turns: &mut turns, last_human: &mut last, rewards: &mut rewards,
        terminated: &mut terminated, truncated: &mut truncated, masks: Some(&mut masks), beliefs: None, features: None };
    let mut actions = vec![0i64; n];
    env.reset(&mut batch).unwrap();
    let t = std::time::Instant::now();
    let k = 3000;
    for _ in 0..k {
        for (i, a) in actions.iter_mut().enumerate() {
            let row = &batch.masks.as_deref().unwrap()[i * w..(i + 1) * w];
            *a = row.iter().position(|&m| m).unwrap() as i64;
        }
        env.step(&actions, &mut batch).unwrap();
    }
    let dt = t.elapsed().as_secs_f64();
    println!("{:.1} ns/step, {:.2} M steps/s", dt / (k * n) as f64 * 1e9, (k * n) as f64 / dt / 1e6);
}
