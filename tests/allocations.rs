//! The allocation claims of `docs/performance.md`, counted: POMCP allocates per tree node,
//! not per simulation, the exact solver allocates per memo entry, not per lookup, and a
//! vectorised environment allocates nothing per step.
//!
//! A global allocator counts the allocations of the calling thread (a thread-local
//! counter, so tests running beside each other do not mix their counts).

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use std::sync::Arc;

use cirl::domains::{ChefWorld, CountChefWorld};
use cirl::env::{Batch, VecEnv};
use cirl::eval::humans::{Equilibrium, Literal, SimulatedHuman};
use cirl::human::{Boltzmann, HumanModel, LiteralHuman, Rational};
use cirl::prelude::{CompiledGame, Solver};
use cirl::solver::Run;
use cirl::solver::{Budget, ExactSolver, Pomcp};

thread_local! {
    static ALLOCATIONS: Cell<u64> = const { Cell::new(0) };
}

/// The system allocator, counting the calls that allocate (`realloc` included).
struct Counting;

fn count() {
    // `try_with`: an allocation while the thread's locals are torn down is not counted.
    let _ = ALLOCATIONS.try_with(|n| n.set(n.get() + 1));
}

// SAFETY: every method forwards to `System` with the caller's arguments, unchanged.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        // SAFETY: the caller's contract for `alloc`, passed on.
        unsafe { System.alloc(layout) }
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        count();
        // SAFETY: as above.
        unsafe { System.alloc_zeroed(layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        // SAFETY: as above.
        unsafe { System.realloc(ptr, layout, new_size) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: as above.
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static COUNTING: Counting = Counting;

/// The allocations `f` makes on this thread, and its result.
fn allocations<R>(f: impl FnOnce() -> R) -> (u64, R) {
    let before = ALLOCATIONS.with(Cell::get);
    let r = f();
    (ALLOCATIONS.with(Cell::get) - before, r)
}

/// A POMCP search allocates when its tree grows (a node's statistics and arms, the node
/// lists' growth, the literal table's blocks), never per simulation: on the authors'
/// default game, whose tree stops growing early, 10× the simulations make (nearly) no
/// more allocations, and both searches make far fewer than one per simulation.
#[test]
fn pomcp_allocates_per_node_not_per_simulation() {
    let recipes = vec![vec![0, 0, 2, 2, 0], vec![0, 2, 0, 2, 0]];
    let world = CountChefWorld::new(5, 2, recipes, 2).unwrap().with_discount(0.95, Some(2)).unwrap();
    let game = CompiledGame::new(&world).unwrap();
    let t = game.tables();
    for human in [HumanModel::pedagogic(Rational), HumanModel::pedagogic(Boltzmann::new(5.0).unwrap())] {
        let search = |sims: u64| {
            let p = Pomcp::new(human.clone()).with_budget(Budget::Simulations(sims)).unwrap().with_seed(3);
            allocations(|| p.search(&**t, 0, t.initial_state(), t.prior(), Run::default()).unwrap())
        };
        // Once, so that the process's table of UCB1's logarithms has the chunks both reach.
        search(200_000);
        let (few, small) = search(20_000);
        let (many, large) = search(200_000);
        let nodes = (small.tree_nodes, large.tree_nodes);
        // A belief node has 11 vectors, an action node 7 with its arms, and the lists of
        // nodes grow by doubling: 16 per node bounds them with room to spare.
        for (allocs, tree_nodes, sims) in [(few, nodes.0, 20_000), (many, nodes.1, 200_000)] {
            assert!(
                allocs <= 16 * tree_nodes as u64 + 200,
                "{allocs} allocations for {tree_nodes} tree nodes in {sims} simulations"
            );
        }
        assert!(
            many <= few + 16 * (nodes.1 - nodes.0) as u64 + 50,
            "20,000 simulations: {few} allocations, {} nodes; 200,000: {many}, {}",
            nodes.0,
            nodes.1
        );
    }
}

/// The exact solver allocates per memo entry it stores (the frame that solves it: its
/// belief and its robot actions' fixed points, whose vectors come back to a pool), not per
/// evaluation of `Q` nor per memo lookup: on seed ChefWorld at horizon 7 a fixed-point
/// iteration evaluates `Q` once per robot action's stage, reading the memo or the
/// closed-form last turn per human action, more than ten iterations per entry, and the
/// solve allocates at most three times per entry.
#[test]
fn the_exact_solver_allocates_per_entry_not_per_lookup() {
    let game = CompiledGame::new(&ChefWorld::paper().with_horizon(7).unwrap()).unwrap();
    let solver = ExactSolver::new(HumanModel::pedagogic(Boltzmann::new(5.0).unwrap()));
    let (allocs, solution) = allocations(|| solver.solve(&game, Run::default()).unwrap());
    let entries = solution.stats().memo_nodes() as u64;
    let iterations = solution.stats().fixed_point_iterations as u64;
    assert!(entries > 10_000 && iterations > 10 * entries, "{entries} entries, {iterations} iterations");
    assert!(allocs <= 3 * entries, "{allocs} allocations for {entries} memo entries ({iterations} iterations)");
}

/// A vectorised environment steps its copies into the caller's buffers without
/// allocating, resets of ended episodes included, against the literal human and against
/// the pedagogic human (her equilibrium's lookups and belief updates reuse her buffers):
/// seed ChefWorld, 64 copies, 2,000 steps (about 600 episodes) after 200 to warm up.
#[test]
fn a_vector_environment_steps_without_allocating() {
    fn steps<H: SimulatedHuman<ChefWorld>>(mut env: VecEnv<'_, ChefWorld, H>) -> u64 {
        let (n, w) = (env.len(), env.robot_actions().len());
        let (mut states, mut turns, mut last, mut rewards) = (vec![0; n], vec![0; n], vec![0; n], vec![0.0; n]);
        let (mut terminated, mut truncated, mut masks) = (vec![false; n], vec![false; n], vec![false; n * w]);
        let mut batch = Batch {
            states: &mut states,
            turns: &mut turns,
            last_human: &mut last,
            rewards: &mut rewards,
            terminated: &mut terminated,
            truncated: &mut truncated,
            masks: Some(&mut masks),
            beliefs: None,
            features: None,
        };
        let mut actions = vec![0i64; n];
        env.reset(&mut batch).unwrap();
        let mut run = |k: usize, batch: &mut Batch<'_>| {
            for step in 0..k {
                for (i, a) in actions.iter_mut().enumerate() {
                    // An allowed action that varies with the copy and the step.
                    let row = &batch.masks.as_deref().unwrap()[i * w..(i + 1) * w];
                    let allowed = row.iter().filter(|&&m| m).count();
                    let pick = (i + step) % allowed;
                    *a = row.iter().enumerate().filter(|(_, m)| **m).nth(pick).unwrap().0 as i64;
                }
                env.step(&actions, batch).unwrap();
            }
        };
        run(200, &mut batch);
        allocations(|| run(2000, &mut batch)).0
    }
    let game = CompiledGame::new(&ChefWorld::paper()).unwrap();
    let beta = Boltzmann::new(5.0).unwrap();
    let lit = Arc::new(LiteralHuman::new(game.tables(), &beta).unwrap());
    let literal = VecEnv::new(&game, 64, |_| Literal::new(Arc::clone(&lit)), 1).unwrap();
    assert_eq!(steps(literal), 0, "the literal human");
    let tree = Arc::new(ExactSolver::new(HumanModel::pedagogic(beta)).solve(&game, Run::default()).unwrap());
    let pedagogic = VecEnv::new(&game, 64, |_| Equilibrium::shared(Arc::clone(&tree), Arc::clone(&lit)), 1).unwrap();
    assert_eq!(steps(pedagogic), 0, "the pedagogic human");
}
