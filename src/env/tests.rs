use super::*;
use crate::prelude::*;

use crate::eval::humans::{Equilibrium, Literal};
use crate::game::{RobotActionId, Views};

fn table1() -> CompiledGame<CountChefWorld> {
    CompiledGame::new(&CountChefWorld::table1()).unwrap()
}

fn seed_chefworld() -> CompiledGame<ChefWorld> {
    CompiledGame::new(&ChefWorld::paper()).unwrap()
}

/// Plays one episode of `robot` in `env` (already reset), returning its steps as
/// (state, robot action, human action, reward, next state).
fn drive<G: CirlGame, H: SimulatedHuman<G>>(
    env: &mut Env<'_, G, CompiledGame<G>, H>,
    robot: &mut dyn Robot,
) -> Vec<(StateId, RobotActionId, HumanActionId, f64, StateId)> {
    let mut game = env.game().clone();
    robot.reset(&game).unwrap();
    let mut out = Vec::new();
    while !env.is_done() {
        let (t, s) = (env.observation().turn, env.observation().state);
        let r = robot.act(&mut game, t, s).unwrap();
        let step = env.step(r).unwrap();
        robot.observe(&game, t, s, step.turn.human_action, step.turn.next_state).unwrap();
        out.push((s, r, step.turn.human_action, step.turn.reward, step.turn.next_state));
    }
    out
}

#[test]
fn episodes_are_those_of_the_closed_loop_bit_for_bit() {
    // The same robot, human, objective and seed: the same draws, so the same episode.
    fn check<G: CirlGame>(game: &CompiledGame<G>) {
        let beta = Boltzmann::new(5.0).unwrap();
        let cirl = ExactSolver::new(HumanModel::pedagogic(beta)).solve(game, Run::default()).unwrap();
        let lit = LiteralHuman::new(game.tables(), &beta).unwrap();
        for seed in 0..20u64 {
            for k in 0..game.tables().num_objectives() {
                let theta = ObjectiveId::new(k);
                let objective = game.objective(theta).unwrap().clone();
                let mut human = Equilibrium::new(&cirl, lit.clone());
                let ep =
                    closed_loop(game, &mut BeliefRobot::new(&cirl), &mut human, &objective, None, &mut seeded(seed))
                        .unwrap();
                let mut env = Env::new(game.clone(), Equilibrium::new(&cirl, lit.clone()), seed).unwrap();
                env.reset_to(theta).unwrap();
                let steps = drive(&mut env, &mut BeliefRobot::new(&cirl));
                assert_eq!(steps.len(), ep.steps.len(), "seed {seed}, θ {k}");
                for (mine, theirs) in steps.iter().zip(&ep.steps) {
                    let s = mine.0;
                    assert_eq!(game.state(s).unwrap(), &theirs.state);
                    assert_eq!(game.robot_action(s, mine.1).unwrap(), &theirs.robot_action);
                    assert_eq!(game.human_action(s, mine.2).unwrap(), &theirs.human_action);
                    assert_eq!(mine.3.to_bits(), theirs.reward.to_bits());
                    assert_eq!(game.state(mine.4).unwrap(), &theirs.next_state);
                }
            }
        }
    }
    check(&table1());
    check(&seed_chefworld());
}

#[test]
fn mean_return_is_the_exact_value_within_its_standard_error() {
    // θ drawn from the prior at each reset, episodes played by the pragmatic robot against
    // the pedagogic human it assumes: the mean return estimates the exact value of
    // `evaluate_robot` (the tree's value, from the method: 0.9727 on Table 1 at β = 5).
    fn check<G: CirlGame>(game: &CompiledGame<G>, episodes: usize) {
        let beta = Boltzmann::new(5.0).unwrap();
        let cirl = ExactSolver::new(HumanModel::pedagogic(beta)).solve(game, Run::default()).unwrap();
        let lit = LiteralHuman::new(game.tables(), &beta).unwrap();
        let human = Equilibrium::new(&cirl, lit);
        let exact = evaluate_robot(game, &BeliefRobot::new(&cirl), &human).unwrap().expected;
        let gamma = game.tables().discount();
        let mut env = Env::new(game.clone(), human, 11).unwrap();
        let (mut sum, mut sq) = (0.0, 0.0);
        for _ in 0..episodes {
            env.reset().unwrap();
            let steps = drive(&mut env, &mut BeliefRobot::new(&cirl));
            let ret: f64 = steps.iter().enumerate().map(|(t, s)| gamma.powi(t as i32) * s.3).sum();
            sum += ret;
            sq += ret * ret;
        }
        let n = episodes as f64;
        let mean = sum / n;
        let se = ((sq / n - mean * mean).max(0.0) / n).sqrt();
        assert!((mean - exact).abs() <= 4.0 * se.max(1e-3 / n.sqrt()), "mean {mean}, exact {exact}, se {se}");
    }
    check(&table1(), 4000);
    check(&seed_chefworld(), 4000);
}

#[test]
fn the_objectives_follow_the_prior() {
    let prior = vec![0.1, 0.2, 0.3, 0.4];
    let game = CompiledGame::new(&CountChefWorld::table1().with_prior(prior.clone()).unwrap()).unwrap();
    let mut env = Env::new(game, Literal::rule(Rational), 3).unwrap();
    let n = 10_000;
    let mut counts = [0usize; 4];
    for _ in 0..n {
        counts[env.reset().unwrap().index()] += 1;
    }
    for (c, p) in counts.iter().zip(&prior) {
        // Within 4 binomial standard errors, sqrt(p(1 − p)/n) ≤ 0.005.
        let f = *c as f64 / n as f64;
        assert!((f - p).abs() < 4.0 * (p * (1.0 - p) / n as f64).sqrt(), "{counts:?}");
    }
}

#[test]
fn the_belief_view_is_the_literal_robots_belief() {
    // The IRL robot's belief along its own tree is eq. 2 under the literal human: the
    // view with literal humans gives the same numbers.
    let game = seed_chefworld();
    let beta = Boltzmann::new(5.0).unwrap();
    let irl = ExactSolver::new(HumanModel::literal(beta)).solve(&game, Run::default()).unwrap();
    let lit = LiteralHuman::new(game.tables(), &beta).unwrap();
    let view = BeliefView::new(game.tables().num_objectives(), |_| Literal::new(lit.clone())).unwrap();
    let mut env = Env::new(game.clone(), Literal::new(lit.clone()), 5).unwrap().with_belief(view).unwrap();
    for _ in 0..50 {
        env.reset().unwrap();
        let mut robot = BeliefRobot::new(&irl);
        let mut g = game.clone();
        robot.reset(&g).unwrap();
        while !env.is_done() {
            let (t, s) = (env.observation().turn, env.observation().state);
            let r = robot.act(&mut g, t, s).unwrap();
            let step = env.step(r).unwrap();
            robot.observe(&g, t, s, step.turn.human_action, step.turn.next_state).unwrap();
            let view = env.observation().belief.unwrap();
            for (a, b) in view.iter().zip(robot.belief().iter()) {
                assert!((a - b).abs() < 1e-12, "{view:?} against {:?}", robot.belief());
            }
        }
        assert_eq!(env.belief_view().unwrap().off_model(), 0);
    }
}

#[test]
fn an_answer_the_model_rules_out_leaves_the_belief() {
    // A model in which the human always gives her first answer; a uniform human gives the
    // others too: the belief stays put on those turns, and they are counted.
    let game = table1();
    let first = |_: usize, _: &CountState, _: &CountAction, _: &Vec<u8>, a: &[CountAction]| {
        (0..a.len()).map(|i| if i == 0 { 1.0 } else { 0.0 }).collect::<Vec<f64>>()
    };
    let view = BeliefView::new(game.tables().num_objectives(), |_| humans::FromFn::new(first)).unwrap();
    let mut env = Env::new(game.clone(), humans::Uniform, 2).unwrap().with_belief(view).unwrap();
    let (mut off, mut turns) = (0, 0);
    for _ in 0..200 {
        env.reset().unwrap();
        while !env.is_done() {
            let before = env.observation().belief.unwrap().to_vec();
            let n_off = env.belief_view().unwrap().off_model();
            let step = env.step(RobotActionId::new(0)).unwrap();
            let b = env.observation().belief.unwrap();
            let ruled_out = step.turn.human_action.index() != 0;
            assert_eq!(env.belief_view().unwrap().off_model() - n_off, usize::from(ruled_out));
            // The model's likelihood is the same for every θ: the belief never moves.
            assert_eq!(b, &before[..]);
            turns += 1;
        }
        off += env.belief_view().unwrap().off_model();
    }
    assert!(off > 0 && off < turns, "{off} of {turns} answers off the model");
}

#[test]
fn bad_steps_are_typed_errors() {
    let game = table1();
    let mut env = Env::new(game.clone(), Literal::rule(Rational), 0).unwrap();
    let (nr, _) = game.num_actions(env.observation().state).unwrap();
    assert!(matches!(env.step(RobotActionId::new(nr)), Err(Error::IdOutOfRange { what: "robot action", .. })));
    while !env.is_done() {
        env.step(RobotActionId::new(0)).unwrap();
    }
    let turns = env.observation().turn;
    assert_eq!(env.step(RobotActionId::new(0)), Err(Error::EpisodeOver { turns }));
    assert!(matches!(env.reset_to(ObjectiveId::new(9)), Err(Error::IdOutOfRange { what: "objective", .. })));
    assert!(matches!(
        Env::with_max_turns(game.clone(), Literal::rule(Rational), 0, 0),
        Err(Error::InvalidParameter { name: "max_turns", .. })
    ));
    let short = Env::with_max_turns(game.clone(), Literal::rule(Rational), 0, 1).unwrap();
    assert_eq!(short.max_turns(), 1);
    let view = BeliefView::new(5, |_| Literal::rule(Rational)).unwrap();
    assert!(matches!(env.with_belief(view), Err(Error::LengthMismatch { .. })));
    assert!(matches!(BeliefView::<CountChefWorld>::new(0, |_| humans::Uniform), Err(Error::EmptySet { .. })));
}

#[test]
fn a_cap_truncates_and_the_horizon_terminates() {
    let game = table1();
    let mut env = Env::with_max_turns(game.clone(), Literal::rule(Rational), 0, 1).unwrap();
    let step = env.step(RobotActionId::new(0)).unwrap();
    assert!(step.truncated && !step.terminated);
    let mut env = Env::new(game, Literal::rule(Rational), 0).unwrap();
    let mut last = None;
    while !env.is_done() {
        last = Some(env.step(RobotActionId::new(0)).unwrap());
    }
    let last = last.unwrap();
    assert!(last.terminated && !last.truncated);
}

#[test]
fn the_union_of_actions_maps_back_to_each_state() {
    let game = seed_chefworld();
    let actions = Actions::robot(&game).unwrap();
    let mut mask = vec![false; actions.len()];
    for s in game.tables().states() {
        actions.mask(s, &mut mask).unwrap();
        let own = game.robot_actions(s).unwrap();
        assert_eq!(mask.iter().filter(|&&m| m).count(), own.len());
        for (local, a) in own.iter().enumerate() {
            let i = actions.global(s, local).unwrap();
            assert_eq!(&actions.labels()[i], a);
            assert_eq!(actions.local(s, i).unwrap(), local);
        }
        if let Some(i) = mask.iter().position(|&m| !m) {
            assert!(matches!(actions.local(s, i), Err(Error::IdOutOfRange { .. })));
        }
    }
    assert!(matches!(actions.mask(StateId::new(0), &mut [false; 1]), Err(Error::LengthMismatch { .. })));
    let n = game.tables().num_states();
    assert!(matches!(actions.of_state(StateId::new(n)), Err(Error::IdOutOfRange { .. })));
}

/// Buffers for `n` copies with masks of width `w`.
struct Buffers {
    states: Vec<i64>,
    turns: Vec<i64>,
    last_human: Vec<i64>,
    rewards: Vec<f64>,
    terminated: Vec<bool>,
    truncated: Vec<bool>,
    masks: Vec<bool>,
}

impl Buffers {
    fn new(n: usize, w: usize) -> Self {
        Self {
            states: vec![0; n],
            turns: vec![0; n],
            last_human: vec![0; n],
            rewards: vec![0.0; n],
            terminated: vec![false; n],
            truncated: vec![false; n],
            masks: vec![false; n * w],
        }
    }

    fn batch(&mut self) -> Batch<'_> {
        Batch {
            states: &mut self.states,
            turns: &mut self.turns,
            last_human: &mut self.last_human,
            rewards: &mut self.rewards,
            terminated: &mut self.terminated,
            truncated: &mut self.truncated,
            masks: Some(&mut self.masks),
            beliefs: None,
            features: None,
        }
    }
}

/// The first allowed action of each copy, from the masks.
fn first_allowed(masks: &[bool], w: usize) -> Vec<i64> {
    masks.chunks(w).map(|row| row.iter().position(|&m| m).unwrap() as i64).collect()
}

#[test]
fn copies_reset_on_the_step_after_their_episode_ends() {
    let game = table1();
    let beta = Boltzmann::new(5.0).unwrap();
    let mut env = VecEnv::new(&game, 3, |_| Literal::rule(beta), 9).unwrap();
    let w = env.robot_actions().len();
    let mut buf = Buffers::new(3, w);
    env.reset(&mut buf.batch()).unwrap();
    assert!(buf.turns.iter().all(|&t| t == 0) && buf.last_human.iter().all(|&h| h == -1));
    let horizon = game.tables().horizon().unwrap() as i64;
    for k in 1..=3 * horizon {
        let actions = first_allowed(&buf.masks, w);
        env.step(&actions, &mut buf.batch()).unwrap();
        let turn = (k - 1) % (horizon + 1) + 1;
        if turn == horizon + 1 {
            // The step after the end: a new episode, reward 0, no flags.
            assert!(buf.turns.iter().all(|&t| t == 0), "{:?}", buf.turns);
            assert!(buf.rewards.iter().all(|&r| r == 0.0) && buf.terminated.iter().all(|&d| !d));
        } else {
            assert!(buf.turns.iter().all(|&t| t == turn));
            assert!(buf.last_human.iter().all(|&h| h >= 0 && (h as usize) < env.human_actions().len()));
            assert_eq!(buf.terminated.iter().all(|&d| d), turn == horizon);
        }
    }
}

#[test]
fn the_same_seed_steps_the_same_copies() {
    let game = seed_chefworld();
    let beta = Boltzmann::new(5.0).unwrap();
    let run = || {
        let mut env = VecEnv::new(&game, 8, |_| Literal::rule(beta), 4).unwrap();
        let w = env.robot_actions().len();
        let mut buf = Buffers::new(8, w);
        env.reset(&mut buf.batch()).unwrap();
        let mut trace = Vec::new();
        for _ in 0..40 {
            let actions = first_allowed(&buf.masks, w);
            env.step(&actions, &mut buf.batch()).unwrap();
            trace.push((
                buf.states.clone(),
                buf.last_human.clone(),
                buf.rewards.iter().map(|r| r.to_bits()).collect::<Vec<_>>(),
            ));
        }
        trace
    };
    assert_eq!(run(), run());
}

#[test]
fn bad_batches_are_typed_errors_before_any_copy_moves() {
    let game = table1();
    let beta = Boltzmann::new(5.0).unwrap();
    assert!(matches!(VecEnv::new(&game, 0, |_| Literal::rule(beta), 0), Err(Error::EmptySet { .. })));
    let huge = VecEnv::new(&game, usize::MAX / 4, |_| Literal::rule(beta), 0);
    assert!(matches!(huge, Err(Error::BudgetExceeded { .. })));
    let mut env = VecEnv::new(&game, 2, |_| Literal::rule(beta), 0).unwrap();
    let w = env.robot_actions().len();
    let mut buf = Buffers::new(2, w);
    env.reset(&mut buf.batch()).unwrap();
    let mut actions = first_allowed(&buf.masks, w);
    assert!(matches!(env.step(&actions[..1], &mut buf.batch()), Err(Error::LengthMismatch { .. })));
    // Copy 1's action is outside its mask: refused, and copy 0 has not moved.
    let blocked = buf.masks[w..].iter().position(|&m| !m);
    actions[1] = blocked.map_or(w as i64, |i| i as i64);
    assert!(matches!(env.step(&actions, &mut buf.batch()), Err(Error::IdOutOfRange { .. })));
    actions[1] = -1;
    assert!(matches!(env.step(&actions, &mut buf.batch()), Err(Error::InvalidParameter { name: "robot action", .. })));
    assert_eq!(env.get(0).unwrap().observation().turn, 0);
    let mut short = Buffers::new(1, w);
    assert!(matches!(env.reset(&mut short.batch()), Err(Error::LengthMismatch { .. })));
    let mut beliefs = vec![0.0; 2 * game.tables().num_objectives()];
    let mut b = buf.batch();
    b.beliefs = Some(&mut beliefs);
    assert!(matches!(env.reset(&mut b), Err(Error::Unsupported { .. })));
}

/// Table 1's counts of each ingredient, or -1 for a ruined dish.
fn counts(s: &CountState, row: &mut [f32]) {
    match s {
        CountState::Counts(c) => row.iter_mut().zip(c).for_each(|(r, &c)| *r = c as f32),
        CountState::Ruined => row.fill(-1.0),
    }
}

#[test]
fn copies_write_their_beliefs_and_features() {
    let game = table1();
    let beta = Boltzmann::new(5.0).unwrap();
    let nt = game.tables().num_objectives();
    let env = VecEnv::new(&game, 2, |_| Literal::rule(beta), 0).unwrap();
    let mut env = env
        .with_beliefs(|_| BeliefView::new(nt, |_| Literal::rule(beta)))
        .unwrap()
        .with_features(3, |s: &CountState, row: &mut [f32]| counts(s, row));
    let w = env.robot_actions().len();
    let mut buf = Buffers::new(2, w);
    let (mut beliefs, mut features) = (vec![0.0; 2 * nt], vec![0.0f32; 2 * 3]);
    for k in 0..2 {
        let mut b = buf.batch();
        b.beliefs = Some(&mut beliefs);
        b.features = Some(&mut features);
        if k == 0 {
            env.reset(&mut b).unwrap();
        } else {
            let actions = first_allowed(b.masks.as_deref().unwrap(), w);
            env.step(&actions, &mut b).unwrap();
        }
        for (i, row) in beliefs.chunks(nt).enumerate() {
            assert_eq!(row, env.get(i).unwrap().observation().belief.unwrap());
        }
        for (i, row) in features.chunks(3).enumerate() {
            let s = game.state(env.get(i).unwrap().observation().state).unwrap();
            let mut want = [0.0f32; 3];
            counts(s, &mut want);
            assert_eq!(row, &want[..]);
        }
    }
}

/// The table of (turn, state, last human action) that plays the tree's robot actions
/// along its reachable nodes (and the first allowed action elsewhere), or `None` if two
/// nodes of one cell want different actions.
fn table_of_tree(game: &CompiledGame<CountChefWorld>, tree: &TreeSolution) -> Option<Vec<i64>> {
    let (robot, human) = (Actions::robot(game).unwrap(), Actions::human(game).unwrap());
    let t = game.tables();
    let (turns, ns, nh) = (t.horizon().unwrap(), t.num_states(), human.len() + 1);
    let mut table = vec![-1i64; turns * ns * nh];
    let cell = |turn: usize, s: StateId, last: usize| (turn * ns + s.index()) * nh + last;
    let mut stack = vec![(tree.root().unwrap(), 0usize)];
    while let Some((id, last)) = stack.pop() {
        let node = tree.node(id).unwrap();
        let a = robot.global(node.state, node.robot_action.index()).unwrap() as i64;
        let k = cell(node.turn, node.state, last);
        if table[k] >= 0 && table[k] != a {
            return None;
        }
        table[k] = a;
        for c in &node.children {
            if let Some(next) = c.node {
                stack.push((next, human.global(node.state, c.human_action.index()).unwrap() + 1));
            }
        }
    }
    for s in t.states() {
        let first = robot.of_state(s).unwrap().iter().copied().min().unwrap_or(0) as i64;
        for turn in 0..turns {
            for last in 0..nh {
                let k = cell(turn, s, last);
                if table[k] < 0 {
                    table[k] = first;
                }
            }
        }
    }
    Some(table)
}

#[test]
fn a_table_of_the_trees_actions_earns_the_optimum() {
    // On Table 1 (two turns) the pragmatic robot's action is a function of the turn, the
    // state and the human's last action: the table robot that copies it has its exact
    // value (the paper's CIRL cell at β = 5 is 0.9727), and the first-action table less.
    let game = table1();
    let beta = Boltzmann::new(5.0).unwrap();
    let cirl = ExactSolver::new(HumanModel::pedagogic(beta)).solve(&game, Run::default()).unwrap();
    let her = Equilibrium::new(&cirl, LiteralHuman::new(game.tables(), &beta).unwrap());
    let table = table_of_tree(&game, &cirl).expect("one action per cell");
    let robot = TableRobot::new(&game, &table).unwrap();
    let v = evaluate_robot(&game, &robot, &her).unwrap().expected;
    assert!((v - cirl.expected_value()).abs() < 1e-12, "{v} against {}", cirl.expected_value());
    assert!((v - 0.9727).abs() < 5e-5);
}

#[test]
fn bad_tables_are_typed_errors() {
    let game = table1();
    let (robot, human) = (Actions::robot(&game).unwrap(), Actions::human(&game).unwrap());
    let t = game.tables();
    let n = t.horizon().unwrap() * t.num_states() * (human.len() + 1);
    assert!(matches!(TableRobot::new(&game, &vec![0; n - 1]), Err(Error::LengthMismatch { .. })));
    // Entries that are not actions are refused when they are played, not before.
    let beta = Boltzmann::new(5.0).unwrap();
    let lit = Literal::new(LiteralHuman::new(t, &beta).unwrap());
    for bad in [robot.len() as i64, -1] {
        let r = TableRobot::new(&game, &vec![bad; n]).unwrap();
        assert!(matches!(
            evaluate_robot(&game, &r, &lit),
            Err(Error::Unknown { what: "robot action of the policy table", .. })
        ));
    }
    // A bad entry at a cell no episode reaches is never read: turn 1 at the start state
    // (the tree's robot adds an ingredient at turn 0, so no episode is still there).
    let cirl = ExactSolver::new(HumanModel::pedagogic(beta)).solve(&game, Run::default()).unwrap();
    let mut table = table_of_tree(&game, &cirl).unwrap();
    let nh = human.len() + 1;
    let cell = (t.num_states() + t.initial_state().index()) * nh;
    table[cell..cell + nh].fill(-7);
    let r = TableRobot::new(&game, &table).unwrap();
    let her = Equilibrium::new(&cirl, LiteralHuman::new(t, &beta).unwrap());
    assert!((evaluate_robot(&game, &r, &her).unwrap().expected - cirl.expected_value()).abs() < 1e-12);
    // A table robot of Table 1 refuses seed ChefWorld.
    let mut r = TableRobot::new(&game, &table_of_tree(&game, &cirl).unwrap()).unwrap();
    let other = seed_chefworld();
    assert!(matches!(r.reset(&&other), Err(Error::WrongGame { .. })));
}

/// Two turns: state `a` with two human actions, then `b` with three (the human's answer
/// pays under objective 0 if it is her first action, under 1 if her last).
fn two_then_three() -> CompiledGame<crate::game::TabularGame> {
    use crate::game::{TabularGame, TabularState};
    let state = |name: &str, nh: usize, next: usize| TabularState {
        name: name.into(),
        terminal: false,
        human_actions: (0..nh).map(|h| format!("h{h}")).collect(),
        robot_actions: vec!["r".into()],
        transitions: (0..nh).map(|_| vec![vec![(next, 1.0)]]).collect(),
        rewards: (0..nh).map(|h| vec![vec![f64::from(u8::from(h == 0)), f64::from(u8::from(h + 1 == nh))]]).collect(),
    };
    let states = vec![state("a", 2, 1), state("b", 3, 2), TabularState::terminal("end")];
    CompiledGame::new(
        &TabularGame::new(vec!["o0".into(), "o1".into()], states, 0, vec![0.5, 0.5], 1.0, Some(2)).unwrap(),
    )
    .unwrap()
}

#[test]
fn a_pedagogic_human_not_asked_for_a_turn_loses_track_instead_of_failing() {
    // A belief view skips the θ it rules out: that θ's human observes a turn she gave no
    // policy for. She must not read the answer against her previous turn's node (two
    // actions there, three here).
    let game = two_then_three();
    let beta = Boltzmann::new(5.0).unwrap();
    let tree = ExactSolver::new(HumanModel::pedagogic(beta)).solve(&game, Run::default()).unwrap();
    let lit = LiteralHuman::new(game.tables(), &beta).unwrap();
    let mut her = Equilibrium::new(&tree, lit);
    let g = &game;
    let (r, s0, s1, s2) = (RobotActionId::new(0), StateId::new(0), StateId::new(1), StateId::new(2));
    SimulatedHuman::<crate::game::TabularGame>::reset(&mut her, &g, ObjectiveId::new(0)).unwrap();
    let mut pi = Vec::new();
    her.policy_into(&g, 0, s0, r, &mut pi).unwrap();
    her.observe(&g, 0, s0, r, HumanActionId::new(1), s1).unwrap();
    // Turn 1: not asked; answer 2 exists in `b` only.
    her.observe(&g, 1, s1, r, HumanActionId::new(2), s2).unwrap();
    // And the environment with a pedagogic belief view and a uniform human steps through.
    let view =
        BeliefView::new(2, |_| Equilibrium::new(&tree, LiteralHuman::new(game.tables(), &beta).unwrap())).unwrap();
    let mut env = Env::new(game.clone(), humans::Uniform, 0).unwrap().with_belief(view).unwrap();
    for _ in 0..50 {
        env.reset().unwrap();
        while !env.is_done() {
            env.step(r).unwrap();
        }
    }
}

#[test]
fn a_table_of_junk_counts_on_the_memory_budget() {
    // A one-state loop of 1,000 turns compiles in a few kB, and its table has 2,000
    // entries: under a budget of 16 kB, which holds the compile and a valid table (8 kB),
    // a table whose every entry is not an action (each kept for its error, 64 bytes more:
    // 136 kB) passes the budget while it is built.
    use crate::game::{CompileOptions, TabularGame, TabularState};
    let state = TabularState {
        name: "s".into(),
        terminal: false,
        human_actions: vec!["h".into()],
        robot_actions: vec!["r".into()],
        transitions: vec![vec![vec![(0, 1.0)]]],
        rewards: vec![vec![vec![1.0]]],
    };
    let game = TabularGame::new(vec!["o".into()], vec![state], 0, vec![1.0], 1.0, Some(1000)).unwrap();
    let opts = CompileOptions::default().with_limits(Limits::default().with_memory(16_000).unwrap());
    let game = CompiledGame::with_options(&game, opts).unwrap();
    let n = 1000 * 2;
    assert!(TableRobot::new(&game, &vec![0; n]).is_ok());
    assert!(matches!(
        TableRobot::new(&game, &vec![-1; n]),
        Err(Error::BudgetExceeded { what: "bytes of the policy table", .. })
    ));
}

/// The stochastic table of `tables` mixed `weights`: entry `k`'s distribution puts
/// `weights[i]` on `tables[i][k]` (each a union index of a robot action).
fn mixed(tables: &[&[i64]], weights: &[f64], width: usize) -> Vec<f64> {
    let mut probs = vec![0.0; tables[0].len() * width];
    for (table, &w) in tables.iter().zip(weights) {
        for (k, &a) in table.iter().enumerate() {
            probs[k * width + a as usize] += w;
        }
    }
    probs
}

#[test]
fn a_stochastic_table_is_certified_exactly() {
    // On Table 1 against the pedagogic human at β = 5:
    // - the point masses of the tree's table are that table, to the bit;
    // - a table that mixes two tables at turn 0 only (they agree at every later turn, so
    //   the episodes split at the root) is worth the mixture of their values;
    // - its closed-loop returns, drawn with the robot's own generator, average to its
    //   exact value within 4 standard errors.
    let game = table1();
    let robot_union = Actions::robot(&game).unwrap();
    let width = robot_union.len();
    let beta = Boltzmann::new(5.0).unwrap();
    let cirl = ExactSolver::new(HumanModel::pedagogic(beta)).solve(&game, Run::default()).unwrap();
    let her = Equilibrium::new(&cirl, LiteralHuman::new(game.tables(), &beta).unwrap());
    let a = table_of_tree(&game, &cirl).unwrap();
    let value = |r: &TableRobot| evaluate_robot(&game, r, &her).unwrap().expected;
    let point = TableRobot::stochastic(&game, &mixed(&[&a], &[1.0], width)).unwrap();
    assert_eq!(value(&point).to_bits(), value(&TableRobot::new(&game, &a).unwrap()).to_bits());
    let t = game.tables();
    let first_turn = t.num_states() * (Actions::human(&game).unwrap().len() + 1);
    let mut b = a.clone();
    for (k, e) in b[..first_turn].iter_mut().enumerate() {
        let own = robot_union.of_state(StateId::new(k % t.num_states())).unwrap_or(&[]);
        if let Some(&other) = own.iter().find(|&&g| g as i64 != *e) {
            *e = other as i64;
        }
    }
    let (va, vb) = (value(&TableRobot::new(&game, &a).unwrap()), value(&TableRobot::new(&game, &b).unwrap()));
    assert!((va - vb).abs() > 1e-3, "{va} {vb}");
    let mix = TableRobot::stochastic(&game, &mixed(&[&a, &b], &[0.3, 0.7], width)).unwrap();
    let exact = value(&mix);
    assert!((exact - (0.3 * va + 0.7 * vb)).abs() < 1e-12, "{exact} against {}", 0.3 * va + 0.7 * vb);
    let mut robot = mix.with_seed(5);
    let mut human = her.clone();
    let e = crate::eval::estimate(&game, &mut robot, &mut human, 4000, None, &mut crate::eval::seeded(6)).unwrap();
    assert!(
        (e.mean - exact).abs() < 4.0 * e.std_error.unwrap(),
        "{} ± {} against {exact}",
        e.mean,
        e.std_error.unwrap()
    );
}

/// Two turns in states whose robot actions differ: `a` allows x and y, `b` y and z (the
/// union x, y, z); one human action, reward 1 for y.
fn x_y_z() -> CompiledGame<crate::game::TabularGame> {
    use crate::game::{TabularGame, TabularState};
    let state = |name: &str, robot: [&str; 2], next: usize| TabularState {
        name: name.into(),
        terminal: false,
        human_actions: vec!["h".into()],
        robot_actions: robot.iter().map(|r| (*r).into()).collect(),
        transitions: vec![vec![vec![(next, 1.0)]; 2]],
        rewards: vec![robot.iter().map(|&r| vec![f64::from(u8::from(r == "y"))]).collect()],
    };
    let states = vec![state("a", ["x", "y"], 1), state("b", ["y", "z"], 2), TabularState::terminal("end")];
    CompiledGame::new(&TabularGame::new(vec!["o".into()], states, 0, vec![1.0], 1.0, Some(2)).unwrap()).unwrap()
}

#[test]
fn bad_stochastic_tables_are_typed_errors_where_they_are_played() {
    let game = x_y_z();
    let width = Actions::robot(&game).unwrap().len();
    assert_eq!(width, 3);
    let cells = 2 * 3 * 2;
    let uniform = humans::Uniform;
    assert!(matches!(TableRobot::stochastic(&game, &vec![0.5; cells * width - 1]), Err(Error::LengthMismatch { .. })));
    assert!(matches!(
        TableRobot::stochastic(&game, &vec![0.5; (cells + 1) * width]),
        Err(Error::LengthMismatch { .. })
    ));
    // Turn 0 plays state a (cells 0 and 1), turn 1 state b (cells 8 and 9; last human 1).
    let mut probs = vec![f64::NAN; cells * width];
    let mut set = |k: usize, row: [f64; 3]| probs[k * width..(k + 1) * width].copy_from_slice(&row);
    set(0, [0.5, 0.5, 0.0]);
    set(3 * 2 + 2 + 1, [0.0, 0.25, 0.75]);
    let ok = TableRobot::stochastic(&game, &probs).unwrap();
    // y pays 1: half the time at turn 0, a quarter at turn 1; junk elsewhere is not read.
    assert!((evaluate_robot(&game, &ok, &uniform).unwrap().expected - 0.75).abs() < 1e-12);
    let played = 3 * 2 + 2 + 1;
    for (row, bad) in [
        ([f64::NAN, 0.5, 0.5], "nan"),
        ([0.0, -0.5, 1.5], "negative"),
        ([0.0, 0.25, 0.5], "sum"),
        ([0.5, 0.5, 0.0], "off the state"),
    ] {
        let mut p = probs.clone();
        p[played * width..(played + 1) * width].copy_from_slice(&row);
        let r = TableRobot::stochastic(&game, &p).unwrap();
        let err = evaluate_robot(&game, &r, &uniform).unwrap_err();
        assert!(matches!(err, Error::InvalidProbability { .. } | Error::NotADistribution { .. }), "{bad}: {err:?}");
    }
}

#[test]
fn a_robots_distribution_is_checked_by_the_exact_evaluation() {
    // A robot of one's own that returns pairs that are not a distribution over the state's
    // actions.
    #[derive(Clone)]
    struct Pairs(Vec<(usize, f64)>, Belief);
    impl Robot for Pairs {
        fn reset(&mut self, _: &dyn Model) -> Result<()> {
            Ok(())
        }
        fn act(&mut self, _: &mut dyn Model, _: usize, _: StateId) -> Result<RobotActionId> {
            Ok(RobotActionId::new(self.0[0].0))
        }
        fn distribution(&mut self, _: &mut dyn Model, _: usize, _: StateId) -> Result<Vec<(RobotActionId, f64)>> {
            Ok(self.0.iter().map(|&(r, p)| (RobotActionId::new(r), p)).collect())
        }
        fn observe(&mut self, _: &dyn Model, _: usize, _: StateId, _: HumanActionId, _: StateId) -> Result<()> {
            Ok(())
        }
        fn belief(&self) -> &Belief {
            &self.1
        }
    }
    let game = x_y_z();
    let b = Belief::uniform(1).unwrap();
    let eval = |pairs: Vec<(usize, f64)>| evaluate_robot(&game, &Pairs(pairs, b.clone()), &humans::Uniform);
    // Half each of a state's two actions: y half the time, 0.5 a turn.
    assert!((eval(vec![(1, 0.5), (0, 0.5)]).unwrap().expected - 1.0).abs() < 1e-12);
    // The same action twice adds up: local 1 is y in a (pays) and z in b (does not).
    assert!((eval(vec![(1, 0.5), (1, 0.5)]).unwrap().expected - 1.0).abs() < 1e-12);
    assert!((eval(vec![(0, 0.5), (0, 0.5)]).unwrap().expected - 1.0).abs() < 1e-12);
    assert!(matches!(eval(vec![(2, 1.0)]), Err(Error::IdOutOfRange { .. })));
    assert!(matches!(eval(vec![(0, 1.5), (1, -0.5)]), Err(Error::InvalidProbability { .. })));
    assert!(matches!(eval(vec![(0, 0.5)]), Err(Error::NotADistribution { .. })));
    assert!(matches!(eval(vec![]), Err(Error::NotADistribution { .. })));
}
