//! Human models, solvers and their results, as the commands use them.

use std::sync::Arc;

use cirl::eval::humans;
use cirl::game::Tables;
use cirl::game::{CompiledGame, TabularGame};
use cirl::human::{ChoiceRule, HumanKind, HumanModel, LiteralHuman, LiteralModel, RuleSpec};
use cirl::pedagogic::Selection;
use cirl::solver::{
    Budget, CoordinatorSolver, ExactSolver, GridSolution, GridSolver, MemoBelief, Observer, PlanSolution, PlanSolver,
    PointBasedSolver, Pomcp, Search, Solution, Solver, TreeSolution,
};
use serde::Serialize;

use crate::spec::CliError;

/// A human model's name on the command line.
pub const HUMANS: [&str; 3] = ["pedagogic", "literal", "irl"];

/// The choice rule of a β given as text: a positive number, or `rational`.
///
/// # Errors
/// An input error for anything else.
pub fn rule(beta: &str) -> Result<Arc<dyn ChoiceRule>, CliError> {
    let spec = match beta.trim() {
        "rational" | "inf" | "infinity" => RuleSpec::Rational,
        b => RuleSpec::Boltzmann { beta: crate::spec::float(b, "beta")? },
    };
    Ok(spec.build()?)
}

/// The human model: `pedagogic`, `literal` (time-indexed) or `irl` (the authors' IRL
/// baseline with discount `gamma_h`), with a choice rule and, for the pedagogic human, a
/// selection.
///
/// # Errors
/// An input error for an unknown kind or selection, or a selection for a literal human.
pub fn human(kind: &str, beta: &str, selection: Option<&str>, gamma_h: f64) -> Result<HumanModel, CliError> {
    let rule = rule(beta)?;
    let h = match kind {
        "pedagogic" => HumanModel::new(HumanKind::Pedagogic, rule),
        "literal" => HumanModel::new(HumanKind::Literal, rule),
        "irl" => HumanModel::new(HumanKind::Literal, rule).with_literal_model(LiteralModel::team_optimal(gamma_h)?)?,
        k => return Err(CliError::input(format!("unknown human model {k:?}: expected {}", HUMANS.join(", ")))),
    };
    match selection {
        None => Ok(h),
        Some(s) => {
            let sel = match s {
                "payoff" => Selection::PayoffDominant,
                "literal" => Selection::LiteralStart,
                "uniform" => Selection::UniformStart,
                "enumerated" => Selection::Enumerated,
                s => {
                    return Err(CliError::input(format!(
                        "unknown selection {s:?}: expected payoff, literal, uniform or enumerated"
                    )));
                }
            };
            Ok(h.with_selection(sel)?)
        }
    }
}

/// Solver settings from the command line.
#[derive(Debug, Clone)]
pub struct SolverOptions {
    /// `tree`, `plans`, `pbvi`, `grid`, `pomcp` or `coordinator`.
    pub solver: String,
    /// PBVI and grid: the simplex grid's resolution.
    pub resolution: Option<usize>,
    /// PBVI: the belief set's size.
    pub points: Option<usize>,
    /// POMCP: simulations.
    pub simulations: u64,
    /// POMCP: the seed.
    pub seed: u64,
    /// Tree: the belief a memo entry's value is computed at (`ExactSolver::with_memo_belief`).
    pub memo_belief: MemoBelief,
}

/// What a solve returns, in the game's names.
#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    /// The solver.
    pub solver: String,
    /// `(objective, value)` in the game's order.
    pub values: Vec<(String, f64)>,
    /// `Σ_θ b0(θ)·V(θ)`.
    pub expected: f64,
    /// POMCP: the standard error of its search statistic.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub std_error: Option<f64>,
    /// How the solve ended, in words.
    pub termination: String,
}

/// A solver's result, kept whole: the exact, plan and grid solutions are policies; a POMCP
/// search is a root decision with its statistics.
// One per solve, never in a collection: boxing the variants would buy nothing.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone)]
pub enum Solved {
    /// `tree`.
    Tree(TreeSolution),
    /// `plans`, `pbvi` and `coordinator`.
    Plans(PlanSolution),
    /// `grid`.
    Grid(GridSolution),
    /// `pomcp`.
    Pomcp(Search),
}

impl Solved {
    /// The solution as a policy; `None` for a POMCP search (not a policy).
    pub fn policy(&self) -> Option<&(dyn Solution + Send + Sync)> {
        match self {
            Solved::Tree(s) => Some(s),
            Solved::Plans(s) => Some(s),
            Solved::Grid(s) => Some(s),
            Solved::Pomcp(_) => None,
        }
    }

    /// The summary in the game's names: values per objective (a POMCP search's per-objective
    /// means, `NaN` for an objective its simulations never drew), the expected value and
    /// how the solve ended.
    pub fn summary(&self, game: &CompiledGame<TabularGame>, solver: &str) -> Summary {
        let named = |v: Vec<f64>| game.objectives().iter().cloned().zip(v).collect();
        match self {
            Solved::Pomcp(s) => Summary {
                solver: solver.to_string(),
                values: named(s.values_by_objective().into_iter().map(|v| v.unwrap_or(f64::NAN)).collect()),
                expected: s.value,
                std_error: s.std_error,
                termination: format!(
                    "{} simulations; the value is POMCP's search mean return, a search statistic, not the policy's value",
                    s.simulations
                ),
            },
            _ => {
                let sol = self.policy().expect("every solution but a search is a policy");
                Summary {
                    solver: solver.to_string(),
                    values: named(sol.values().iter().copied().collect()),
                    expected: sol.expected_value(),
                    std_error: None,
                    termination: termination(sol.termination()),
                }
            }
        }
    }
}

/// A termination in words.
pub fn termination(t: &cirl::solver::Termination) -> String {
    let mut s = format!("{:?}", t.status).to_lowercase();
    if t.fixed_point_runs > 0 {
        s += &format!("; {} fixed-point runs, {} not converged", t.fixed_point_runs, t.nonconverged_runs);
    }
    if let Some(r) = t.residual {
        s += &format!("; residual {r:.3e}");
    }
    s
}

/// Solves `game`'s tables with `human` and the chosen solver, reporting progress to
/// `observer`, and keeps the whole result.
///
/// # Errors
/// An input error for an unknown solver or a bad setting; the solver's errors.
pub fn solve_tables(
    tables: &Arc<Tables>,
    human: HumanModel,
    o: &SolverOptions,
    observer: &mut dyn Observer,
) -> Result<Solved, CliError> {
    if o.memo_belief != MemoBelief::First && o.solver != "tree" {
        return Err(CliError::input(format!("--memo-belief applies to --solver tree only, not {}", o.solver)));
    }
    Ok(match o.solver.as_str() {
        "tree" => {
            Solved::Tree(ExactSolver::new(human).with_memo_belief(o.memo_belief).solve_observed(tables, observer)?)
        }
        "plans" => Solved::Plans(PlanSolver::new(human).solve_observed(tables, observer)?),
        "coordinator" => Solved::Plans(CoordinatorSolver::new(human)?.solve_observed(tables, observer)?),
        "pbvi" => {
            let mut s = PointBasedSolver::new(human);
            if let Some(k) = o.resolution {
                s = s.with_resolution(k)?;
            }
            if let Some(n) = o.points {
                s = s.with_points(n)?;
            }
            Solved::Plans(s.solve_observed(tables, observer)?)
        }
        "grid" => {
            let mut s = GridSolver::new(human);
            if let Some(k) = o.resolution {
                s = s.with_resolution(k)?;
            }
            Solved::Grid(s.solve_observed(tables, observer)?)
        }
        "pomcp" => {
            let p = Pomcp::new(human).with_budget(Budget::Simulations(o.simulations))?.with_seed(o.seed);
            Solved::Pomcp(p.search_observed(tables, 0, tables.initial_state(), tables.prior(), observer)?)
        }
        s => {
            return Err(CliError::input(format!("unknown solver {s:?}: expected {}", SOLVERS.join(", "))));
        }
    })
}

/// The solvers' names.
pub const SOLVERS: [&str; 6] = ["tree", "plans", "pbvi", "grid", "pomcp", "coordinator"];

/// Solves `game` with `human` and the chosen solver, reporting progress to `observer`.
///
/// # Errors
/// As [`solve_tables`].
pub fn solve(
    game: &CompiledGame<TabularGame>,
    human: HumanModel,
    o: &SolverOptions,
    observer: &mut dyn Observer,
) -> Result<Summary, CliError> {
    Ok(solve_tables(game.tables(), human, o, observer)?.summary(game, &o.solver))
}

/// The exact belief-tree solution for a human model.
///
/// # Errors
/// The solver's errors.
pub fn tree(game: &CompiledGame<TabularGame>, human: HumanModel) -> Result<TreeSolution, CliError> {
    Ok(ExactSolver::new(human).solve(game)?)
}

/// A simulated human: `literal`, `pedagogic` (the exact equilibrium's human) or `uniform`.
pub enum Simulated<'a> {
    /// The literal human.
    Literal(humans::Literal),
    /// The pedagogic human of an equilibrium.
    Pedagogic(humans::Equilibrium<'a>),
    /// The uniform human.
    Uniform(humans::Uniform),
}

impl Simulated<'_> {
    /// As a [`humans::SimulatedHuman`].
    pub fn as_dyn(&mut self) -> &mut dyn humans::SimulatedHuman {
        match self {
            Simulated::Literal(h) => h,
            Simulated::Pedagogic(h) => h,
            Simulated::Uniform(h) => h,
        }
    }
}

/// The simulated human of `kind` with rule `beta`; `equilibrium` must be the pedagogic
/// solution for that rule when `kind` is `pedagogic`.
///
/// # Errors
/// An input error for an unknown kind; the literal table's errors.
pub fn simulated<'a>(
    game: &CompiledGame<TabularGame>,
    kind: &str,
    beta: &str,
    equilibrium: Option<&'a TreeSolution>,
) -> Result<Simulated<'a>, CliError> {
    let r = rule(beta)?;
    let lit = LiteralHuman::new(game.tables(), r.as_ref())?;
    Ok(match (kind, equilibrium) {
        ("literal", _) => Simulated::Literal(humans::Literal::new(lit)),
        ("pedagogic", Some(sol)) => Simulated::Pedagogic(humans::Equilibrium::new(sol, lit)),
        ("uniform", _) => Simulated::Uniform(humans::Uniform),
        (k, _) => {
            return Err(CliError::input(format!(
                "unknown simulated human {k:?}: expected literal, pedagogic or uniform"
            )));
        }
    })
}
