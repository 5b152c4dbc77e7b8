//! The run a solve is given: its observer can stop any solver, and its limits replace the
//! game's.

mod common;

use cirl::Error;
use cirl::domains::{ChefWorld, CountChefWorld};
use cirl::game::{CompileOptions, CompiledGame};
use cirl::limits::Limits;
use cirl::prelude::{Solution, Solver};
use cirl::solver::{
    Budget, CoordinatorSolver, ExactSolver, GridSolver, Observer, PlanSolver, PointBasedSolver, Pomcp, Progress, Run,
};
use common::pedagogic;

/// Stops the solve at its `after`-th report, and counts the reports.
struct StopAfter {
    after: usize,
    seen: usize,
}

impl Observer for StopAfter {
    fn progress(&mut self, _: &Progress) {
        self.seen += 1;
    }
    fn cancelled(&mut self) -> bool {
        self.seen >= self.after
    }
}

fn cancelled<S: Solver>(solver: &S, game: &CompiledGame<ChefWorld>) -> (Error, usize) {
    let mut stop = StopAfter { after: 1, seen: 0 };
    let e = solver.solve(game, Run::default().with_observer(&mut stop)).err().expect("the solve stops");
    (e, stop.seen)
}

#[test]
fn an_observer_stops_every_solver_at_its_first_report() {
    let game = CompiledGame::new(&ChefWorld::paper().with_horizon(6).unwrap()).unwrap();
    let h = || pedagogic(5.0);
    let stopped = [
        cancelled(&ExactSolver::new(h()), &game),
        cancelled(&GridSolver::new(h()), &game),
        cancelled(&PlanSolver::new(pedagogic(f64::INFINITY)), &CompiledGame::new(&ChefWorld::paper()).unwrap()),
        cancelled(&PointBasedSolver::new(h()), &game),
        cancelled(
            &CoordinatorSolver::new(pedagogic(f64::INFINITY)).unwrap(),
            &CompiledGame::new(&ChefWorld::paper()).unwrap(),
        ),
    ];
    for (solver, (e, seen)) in ["exact", "grid", "plans", "point-based", "coordinator"].into_iter().zip(stopped) {
        assert!(matches!(e, Error::Cancelled { solver: s, .. } if s == solver), "{solver}: {e}");
        assert_eq!(seen, 1, "{solver} reported again after it was cancelled");
    }
    // A POMCP search too, at its first report (every 1,000 simulations).
    let t = game.tables();
    let p = Pomcp::new(h()).with_budget(Budget::Simulations(100_000)).unwrap();
    let mut stop = StopAfter { after: 1, seen: 0 };
    let e = p.search(&**t, 0, t.initial_state(), t.prior(), Run::default().with_observer(&mut stop)).unwrap_err();
    assert!(matches!(e, Error::Cancelled { solver: "pomcp", done: 1000, .. }), "{e}");
    // An observer that never cancels sees the whole solve, with the same values.
    let mut count = StopAfter { after: usize::MAX, seen: 0 };
    let watched = ExactSolver::new(h()).solve(&game, Run::default().with_observer(&mut count)).unwrap();
    assert!(count.seen >= 1);
    assert_eq!(watched.values(), ExactSolver::new(h()).solve(&game, Run::default()).unwrap().values());
}

#[test]
fn a_runs_limits_replace_the_games() {
    let table1 = CountChefWorld::table1();
    let solver = ExactSolver::new(pedagogic(5.0));
    // A run tighter than the game's default limits: the work budget stops the solve.
    let game = CompiledGame::new(&table1).unwrap();
    let tight = Run::default().with_limits(Limits::default().with_work(10).unwrap());
    let e = solver.solve(&game, tight).unwrap_err();
    assert!(matches!(e, Error::BudgetExceeded { setting: "Limits::with_work", .. }), "{e}");
    // A game compiled under a tight budget solves in a run that raises it, to the same
    // values as the default game.
    let small = Limits::default().with_work(10).unwrap();
    let compiled_small = CompiledGame::with_options(&table1, CompileOptions::default().with_limits(small)).unwrap();
    assert!(solver.solve(&compiled_small, Run::default()).is_err());
    let raised = solver.solve(&compiled_small, Run::default().with_limits(Limits::default())).unwrap();
    assert_eq!(raised.values(), solver.solve(&game, Run::default()).unwrap().values());
    assert_eq!(Run::default().limits(), None);
}
