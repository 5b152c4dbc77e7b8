//! Human models, solvers and their results, as the commands use them.

use std::fmt;
use std::str::FromStr;
use std::sync::Arc;

use cirl::eval::humans;
use cirl::game::Tables;
use cirl::game::{CompiledGame, TabularGame};
use cirl::human::{ChoiceRule, HumanKind, HumanModel, LiteralHuman, LiteralModel, RuleSpec};
use cirl::pedagogic::Selection;
use cirl::solver::Run;
use cirl::solver::{
    Budget, CoordinatorSolver, ExactSolver, GridSolution, GridSolver, MemoBelief, Observer, PlanSolution, PlanSolver,
    PointBasedSolver, Pomcp, Search, Solution, Solver, TreeSolution,
};
use clap::ValueEnum;
use serde::Serialize;

use crate::spec::CliError;

/// The human model the robot assumes: `--human` of `cirl solve`, `--robot` of `cirl
/// simulate`, `--humans` of `cirl sweep`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, ValueEnum)]
pub enum ModelKind {
    /// The pedagogic human of eq. 4.
    Pedagogic,
    /// The time-indexed literal human (eq. 1 on each objective's team-optimal Q).
    Literal,
    /// The authors' IRL baseline: the stationary team-optimal literal human with discount γ_H.
    Irl,
}

/// The pedagogic human's equilibrium selection (`--selection`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, ValueEnum)]
pub enum SelectionRule {
    /// The payoff-dominant equilibrium (the default).
    Payoff,
    /// The fixed point reached from the literal human.
    Literal,
    /// The fixed point reached from the uniform human.
    Uniform,
    /// Every convention and random starts.
    Enumerated,
}

/// A solver's name (`--solver`, `--solvers`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, ValueEnum)]
pub enum SolverKind {
    /// The exact belief-tree equilibrium.
    Tree,
    /// Conditional plans.
    Plans,
    /// Point-based plans.
    Pbvi,
    /// Discretized belief value iteration.
    Grid,
    /// Monte Carlo tree search.
    Pomcp,
    /// The coordinator-POMDP baseline (rational human).
    Coordinator,
}

/// The human who acts in a simulation (`--human` of `cirl simulate`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, ValueEnum)]
pub enum SimulatedKind {
    /// The literal human.
    Literal,
    /// The exact pedagogic equilibrium's human.
    Pedagogic,
    /// The uniformly random human.
    Uniform,
}

/// The exact solver's memo rule (`--memo-belief`, `MemoBelief`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Default, ValueEnum)]
pub enum MemoRule {
    /// The first belief that reached a memo key.
    #[default]
    First,
    /// The centre of the key's cell.
    Centre,
}

impl From<MemoRule> for MemoBelief {
    fn from(m: MemoRule) -> Self {
        match m {
            MemoRule::First => MemoBelief::First,
            MemoRule::Centre => MemoBelief::Centre,
        }
    }
}

/// `Display` as the command line spells a value, and `FromStr` with an input error that
/// names `what` and lists the values (the Python bindings parse their strings with it).
macro_rules! words {
    ($t:ty, $what:literal) => {
        impl fmt::Display for $t {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str(self.to_possible_value().as_ref().map_or("", |p| p.get_name()))
            }
        }

        impl FromStr for $t {
            type Err = CliError;

            fn from_str(s: &str) -> Result<Self, CliError> {
                <$t as ValueEnum>::from_str(s, false).map_err(|_| {
                    let names: Vec<String> = <$t>::value_variants().iter().map(ToString::to_string).collect();
                    CliError::input(format!(concat!("unknown ", $what, " {:?}: expected {}"), s, names.join(", ")))
                })
            }
        }
    };
}

words!(ModelKind, "human model");
words!(SelectionRule, "selection");
words!(SolverKind, "solver");
words!(SimulatedKind, "simulated human");
words!(MemoRule, "memo rule");

/// A β: a positive number, or the rational limit (`rational`, also spelled `inf` or
/// `infinity`). It prints as the shortest text that reads back to the same number, or
/// `rational`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Beta {
    /// The Boltzmann human of this β.
    Boltzmann(f64),
    /// The rational human (β = ∞).
    Rational,
}

impl Beta {
    /// The choice rule.
    ///
    /// # Errors
    /// The library's error for a β out of range.
    pub fn rule(&self) -> Result<Arc<dyn ChoiceRule>, CliError> {
        let spec = match *self {
            Beta::Rational => RuleSpec::Rational,
            Beta::Boltzmann(beta) => RuleSpec::Boltzmann { beta },
        };
        Ok(spec.build()?)
    }
}

impl FromStr for Beta {
    type Err = CliError;

    /// A number or `rational`; [`Beta::rule`] checks the range.
    fn from_str(s: &str) -> Result<Self, CliError> {
        match s.trim() {
            "rational" | "inf" | "infinity" => Ok(Beta::Rational),
            b => Ok(Beta::Boltzmann(crate::spec::float(b, "beta")?)),
        }
    }
}

impl fmt::Display for Beta {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Beta::Rational => f.write_str("rational"),
            Beta::Boltzmann(b) => write!(f, "{b}"),
        }
    }
}

impl From<SelectionRule> for Selection {
    fn from(s: SelectionRule) -> Self {
        match s {
            SelectionRule::Payoff => Selection::PayoffDominant,
            SelectionRule::Literal => Selection::LiteralStart,
            SelectionRule::Uniform => Selection::UniformStart,
            SelectionRule::Enumerated => Selection::Enumerated,
        }
    }
}

/// The human model of `kind` with rule `beta` (`gamma_h` is the IRL baseline's discount).
///
/// # Errors
/// The library's errors for a β or a γ_H out of range.
pub fn human(kind: ModelKind, beta: &Beta, gamma_h: f64) -> Result<HumanModel, CliError> {
    let rule = beta.rule()?;
    Ok(match kind {
        ModelKind::Pedagogic => HumanModel::new(HumanKind::Pedagogic, rule),
        ModelKind::Literal => HumanModel::new(HumanKind::Literal, rule),
        ModelKind::Irl => {
            HumanModel::new(HumanKind::Literal, rule).with_literal_model(LiteralModel::team_optimal(gamma_h)?)?
        }
    })
}

/// Solver settings from the command line.
#[derive(Debug, Clone)]
pub struct SolverOptions {
    /// The solver.
    pub solver: SolverKind,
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
    /// Tree and grid: the equilibrium selection (`ExactSolver::with_selection`).
    pub selection: Option<Selection>,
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
    if o.memo_belief != MemoBelief::First && o.solver != SolverKind::Tree {
        return Err(CliError::input(format!("--memo-belief applies to --solver tree only, not {}", o.solver)));
    }
    if o.selection.is_some() && !matches!(o.solver, SolverKind::Tree | SolverKind::Grid) {
        return Err(CliError::input(format!("--selection applies to --solver tree and grid only, not {}", o.solver)));
    }
    Ok(match o.solver {
        SolverKind::Tree => {
            let mut s = ExactSolver::new(human).with_memo_belief(o.memo_belief);
            if let Some(selection) = o.selection {
                s = s.with_selection(selection)?;
            }
            Solved::Tree(s.solve(tables, Run::default().with_observer(observer))?)
        }
        SolverKind::Plans => {
            Solved::Plans(PlanSolver::new(human).solve(tables, Run::default().with_observer(observer))?)
        }
        SolverKind::Coordinator => {
            Solved::Plans(CoordinatorSolver::new(human)?.solve(tables, Run::default().with_observer(observer))?)
        }
        SolverKind::Pbvi => {
            let mut s = PointBasedSolver::new(human);
            if let Some(k) = o.resolution {
                s = s.with_resolution(k)?;
            }
            if let Some(n) = o.points {
                s = s.with_points(n)?;
            }
            Solved::Plans(s.solve(tables, Run::default().with_observer(observer))?)
        }
        SolverKind::Grid => {
            let mut s = GridSolver::new(human);
            if let Some(k) = o.resolution {
                s = s.with_resolution(k)?;
            }
            if let Some(selection) = o.selection {
                s = s.with_selection(selection)?;
            }
            Solved::Grid(s.solve(tables, Run::default().with_observer(observer))?)
        }
        SolverKind::Pomcp => {
            let p = Pomcp::new(human).with_budget(Budget::Simulations(o.simulations))?.with_seed(o.seed);
            Solved::Pomcp(p.search_observed(tables, 0, tables.initial_state(), tables.prior(), observer)?)
        }
    })
}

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
    Ok(solve_tables(game.tables(), human, o, observer)?.summary(game, &o.solver.to_string()))
}

/// The exact belief-tree solution for a human model.
///
/// # Errors
/// The solver's errors.
pub fn tree(game: &CompiledGame<TabularGame>, human: HumanModel) -> Result<TreeSolution, CliError> {
    Ok(ExactSolver::new(human).solve(game, Run::default())?)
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
/// The library's errors for β or the literal table; an internal error for a pedagogic
/// human without its equilibrium.
pub fn simulated<'a>(
    game: &CompiledGame<TabularGame>,
    kind: SimulatedKind,
    beta: &Beta,
    equilibrium: Option<&'a TreeSolution>,
) -> Result<Simulated<'a>, CliError> {
    let r = beta.rule()?;
    let lit = LiteralHuman::new(game.tables(), r.as_ref())?;
    Ok(match (kind, equilibrium) {
        (SimulatedKind::Literal, _) => Simulated::Literal(humans::Literal::new(lit)),
        (SimulatedKind::Pedagogic, Some(sol)) => Simulated::Pedagogic(humans::Equilibrium::new(sol, lit)),
        (SimulatedKind::Pedagogic, None) => {
            return Err(CliError::internal("the pedagogic simulated human needs its equilibrium"));
        }
        (SimulatedKind::Uniform, _) => Simulated::Uniform(humans::Uniform),
    })
}
