//! Human models, solvers and simulated humans by name, the solver settings, and one
//! entry point that solves a tabular game from them ([`solve_tables`], [`solve`]): what the
//! `cirl` tool's flags and the Python bindings' arguments name.
//!
//! Each enum prints as its name and parses from it (`FromStr`); with the `clap` feature
//! it is also a `clap::ValueEnum` of the same names.

use std::fmt;
use std::str::FromStr;
use std::sync::Arc;

use serde::Serialize;

use crate::eval::humans;
use crate::game::Tables;
use crate::game::{CompiledGame, TabularGame, Views};
use crate::human::{ChoiceRule, HumanKind, HumanModel, LiteralHuman, LiteralModel, RuleSpec};
use crate::pedagogic::Selection;
use crate::solver::Run;
use crate::solver::{
    Budget, CoordinatorSolver, ExactSolver, GridSolution, GridSolver, MemoBelief, Observer, PlanSolution, PlanSolver,
    PointBasedSolver, Pomcp, Search, Solution, Solver, TreeSolution,
};
use crate::spec::{Setting, SpecError};

/// The human model the robot assumes (the `cirl` tool's `--human` of `solve`, `--robot` of
/// `simulate`, `--humans` of `sweep`; Python's `Human(kind)`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum ModelKind {
    /// The pedagogic human of eq. 4.
    Pedagogic,
    /// The time-indexed literal human (eq. 1 on each objective's team-optimal Q).
    Literal,
    /// The authors' IRL baseline: the stationary team-optimal literal human with discount γ_H.
    Irl,
}

/// The pedagogic human's equilibrium selection (`--selection`; Python's `selection=`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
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

/// A solver's name (`--solver`, `--solvers`; Python's `solver=`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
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

/// The human who acts in a simulation (`--human` of `cirl simulate`; Python's `human=`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum SimulatedKind {
    /// The literal human.
    Literal,
    /// The exact pedagogic equilibrium's human.
    Pedagogic,
    /// The uniformly random human.
    Uniform,
}

/// The exact solver's memo rule (`--memo-belief`, `MemoBelief`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Default)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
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

/// The names of an enum's values: `Display` prints a value's name, `FromStr` reads it
/// back (exactly, as `clap` does) with a [`SpecError::UnknownName`] that lists them.
macro_rules! words {
    ($t:ty, $what:literal, [$($v:ident => $name:literal),+ $(,)?]) => {
        impl $t {
            /// Every value, in order.
            pub const ALL: &'static [$t] = &[$(<$t>::$v),+];

            /// The value's name.
            pub fn name(self) -> &'static str {
                match self {
                    $(<$t>::$v => $name),+
                }
            }
        }

        impl fmt::Display for $t {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str(self.name())
            }
        }

        impl FromStr for $t {
            type Err = SpecError;

            fn from_str(s: &str) -> Result<Self, SpecError> {
                Self::ALL.iter().copied().find(|v| v.name() == s).ok_or_else(|| SpecError::UnknownName {
                    what: $what,
                    name: s.to_string(),
                    expected: Self::ALL.iter().map(|v| v.name()).collect(),
                })
            }
        }
    };
}

words!(ModelKind, "human model", [Pedagogic => "pedagogic", Literal => "literal", Irl => "irl"]);
words!(SelectionRule, "selection", [
    Payoff => "payoff",
    Literal => "literal",
    Uniform => "uniform",
    Enumerated => "enumerated",
]);
words!(SolverKind, "solver", [
    Tree => "tree",
    Plans => "plans",
    Pbvi => "pbvi",
    Grid => "grid",
    Pomcp => "pomcp",
    Coordinator => "coordinator",
]);
words!(SimulatedKind, "simulated human", [Literal => "literal", Pedagogic => "pedagogic", Uniform => "uniform"]);
words!(MemoRule, "memo rule", [First => "first", Centre => "centre"]);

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
    pub fn rule(&self) -> crate::Result<Arc<dyn ChoiceRule>> {
        let spec = match *self {
            Beta::Rational => RuleSpec::Rational,
            Beta::Boltzmann(beta) => RuleSpec::Boltzmann { beta },
        };
        spec.build()
    }
}

impl FromStr for Beta {
    type Err = SpecError;

    /// A number or `rational`; [`Beta::rule`] checks the range.
    fn from_str(s: &str) -> Result<Self, SpecError> {
        match s.trim() {
            "rational" | "inf" | "infinity" => Ok(Beta::Rational),
            b => Ok(Beta::Boltzmann(crate::spec::game::float(b, "beta")?)),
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

/// The β of the front ends' default human, the pedagogic human at β = 5 (the paper's
/// Table 1 β), when a game has no human of its own and none is named.
pub const DEFAULT_BETA: Beta = Beta::Boltzmann(5.0);

/// The IRL baseline's default discount γ_H (the authors' 0.95).
pub const DEFAULT_GAMMA_H: f64 = 0.95;

/// The human model of `kind` with rule `beta` (`gamma_h` is the IRL baseline's discount).
///
/// # Errors
/// The library's errors for a β or a γ_H out of range.
pub fn human(kind: ModelKind, beta: &Beta, gamma_h: f64) -> crate::Result<HumanModel> {
    let rule = beta.rule()?;
    Ok(match kind {
        ModelKind::Pedagogic => HumanModel::new(HumanKind::Pedagogic, rule),
        ModelKind::Literal => HumanModel::new(HumanKind::Literal, rule),
        ModelKind::Irl => {
            HumanModel::new(HumanKind::Literal, rule).with_literal_model(LiteralModel::team_optimal(gamma_h)?)?
        }
    })
}

/// A solver and its settings (a setting left `None` takes the solver's default).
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

impl SolverOptions {
    /// `solver` with every setting at its default: 100 000 POMCP simulations from seed 0,
    /// the first belief as the memo belief, and the payoff-dominant selection.
    pub fn new(solver: SolverKind) -> Self {
        let (resolution, points, simulations, seed) = (None, None, 100_000, 0);
        Self { solver, resolution, points, simulations, seed, memo_belief: MemoBelief::First, selection: None }
    }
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
    /// How the solve ended, in words ([`Termination`](crate::solver::Termination)'s
    /// `Display`).
    pub termination: String,
    /// Whether every fixed point and sweep converged (a POMCP search, which ends at its
    /// budget, counts as converged).
    pub converged: bool,
}

/// A solver's result, kept whole: the exact, plan and grid solutions are policies; a POMCP
/// search is a root decision with its statistics. It serialises as the solution it holds
/// (untagged: the solver, which a reader needs to deserialise it, is kept beside it).
// One per solve, never in a collection: boxing the variants would buy nothing.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, Serialize)]
#[serde(untagged)]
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
        let (values, expected, std_error, termination, converged) = match self {
            Solved::Pomcp(s) => (
                s.values_by_objective().into_iter().map(|v| v.unwrap_or(f64::NAN)).collect(),
                s.value,
                s.std_error,
                format!(
                    "{} simulations; the value is POMCP's search mean return, a search statistic, not the policy's value",
                    s.simulations
                ),
                true,
            ),
            _ => {
                let sol = self.policy().expect("every solution but a search is a policy");
                let t = sol.termination();
                (sol.values().iter().copied().collect(), sol.expected_value(), None, termination(t), t.is_converged())
            }
        };
        Summary { solver: solver.to_string(), values: named(values), expected, std_error, termination, converged }
    }
}

/// A termination in words: its `Display`.
pub fn termination(t: &crate::solver::Termination) -> String {
    t.to_string()
}

/// A solver built from its spec with every setting checked, before it meets a game.
// One per solve, never in a collection: boxing the variants would buy nothing.
#[allow(clippy::large_enum_variant)]
enum Built {
    Tree(ExactSolver),
    Plans(PlanSolver),
    Coordinator(CoordinatorSolver),
    Pbvi(PointBasedSolver),
    Grid(GridSolver),
    Pomcp(Pomcp),
}

/// The solver of `o` for `human`, with every check that does not need the game.
fn build(human: HumanModel, o: &SolverOptions) -> Result<Built, SpecError> {
    // A setting given to a solver that does not read it is an error.
    for (setting, given) in
        [(Setting::MemoBelief, o.memo_belief != MemoBelief::First), (Setting::Selection, o.selection.is_some())]
    {
        if given && !setting.solvers().contains(&o.solver) {
            return Err(SpecError::NotApplicable { setting, solver: o.solver });
        }
    }
    Ok(match o.solver {
        SolverKind::Tree => {
            let s = ExactSolver::new(human).with_memo_belief(o.memo_belief);
            Built::Tree(if let Some(x) = o.selection { s.with_selection(x)? } else { s })
        }
        SolverKind::Plans => Built::Plans(PlanSolver::new(human)),
        SolverKind::Coordinator => Built::Coordinator(CoordinatorSolver::new(human)?),
        SolverKind::Pbvi => {
            let s = PointBasedSolver::new(human);
            let s = if let Some(k) = o.resolution { s.with_resolution(k)? } else { s };
            Built::Pbvi(if let Some(n) = o.points { s.with_points(n)? } else { s })
        }
        SolverKind::Grid => {
            let s = GridSolver::new(human);
            let s = if let Some(k) = o.resolution { s.with_resolution(k)? } else { s };
            Built::Grid(if let Some(x) = o.selection { s.with_selection(x)? } else { s })
        }
        SolverKind::Pomcp => {
            let p = Pomcp::new(human).with_budget(Budget::Simulations(o.simulations))?.with_seed(o.seed);
            p.check_literal_model()?;
            Built::Pomcp(p)
        }
    })
}

/// Checks a solve's spec without solving: every setting, and whether the solver takes
/// `human`, as [`solve_tables`] would before it starts. What it passes can still fail on
/// a game (a budget, a game the solver cannot read), but not for a reason of the spec.
///
/// ```
/// use cirl::spec::solve::{self, Beta, ModelKind, SolverKind, SolverOptions};
/// let irl = solve::human(ModelKind::Irl, &Beta::Boltzmann(5.0), 0.95)?;
/// assert!(solve::check(&irl, &SolverOptions::new(SolverKind::Tree)).is_ok());
/// assert!(solve::check(&irl, &SolverOptions::new(SolverKind::Pomcp)).is_err());
/// # Ok::<(), cirl::Error>(())
/// ```
///
/// # Errors
/// As [`solve_tables`]'s errors of the spec: [`SpecError::NotApplicable`], and the
/// library's [`Unsupported`](crate::Error::Unsupported) and
/// [`InvalidParameter`](crate::Error::InvalidParameter).
pub fn check(human: &HumanModel, o: &SolverOptions) -> Result<(), SpecError> {
    build(human.clone(), o).map(drop)
}

/// Solves `game`'s tables with `human` and the chosen solver, reporting progress to
/// `observer`, and keeps the whole result.
///
/// # Errors
/// [`SpecError::NotApplicable`] for a memo rule other than the first belief given to a
/// solver but `tree`, or a selection given to a solver but `tree` and `grid`; the
/// solver's errors.
pub fn solve_tables(
    tables: &Arc<Tables>,
    human: HumanModel,
    o: &SolverOptions,
    observer: &mut dyn Observer,
) -> Result<Solved, SpecError> {
    let run = Run::default().with_observer(observer);
    Ok(match build(human, o)? {
        Built::Tree(s) => Solved::Tree(s.solve(tables, run)?),
        Built::Plans(s) => Solved::Plans(s.solve(tables, run)?),
        Built::Coordinator(s) => Solved::Plans(s.solve(tables, run)?),
        Built::Pbvi(s) => Solved::Plans(s.solve(tables, run)?),
        Built::Grid(s) => Solved::Grid(s.solve(tables, run)?),
        Built::Pomcp(p) => Solved::Pomcp(p.search(&**tables, 0, tables.initial_state(), tables.prior(), run)?),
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
) -> Result<Summary, SpecError> {
    Ok(solve_tables(game.tables(), human, o, observer)?.summary(game, &o.solver.to_string()))
}

/// The exact belief-tree solution for a human model.
///
/// # Errors
/// The solver's errors.
pub fn tree(game: &CompiledGame<TabularGame>, human: HumanModel) -> crate::Result<TreeSolution> {
    ExactSolver::new(human).solve(game, Run::default())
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
    pub fn as_dyn(&mut self) -> &mut dyn humans::SimulatedHuman<TabularGame> {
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
/// The library's errors for β or the literal table; [`SpecError::MissingEquilibrium`] for
/// a pedagogic human without its equilibrium.
pub fn simulated<'a>(
    game: &CompiledGame<TabularGame>,
    kind: SimulatedKind,
    beta: &Beta,
    equilibrium: Option<&'a TreeSolution>,
) -> Result<Simulated<'a>, SpecError> {
    let r = beta.rule()?;
    let lit = LiteralHuman::new(game.tables(), r.as_ref())?;
    Ok(match (kind, equilibrium) {
        (SimulatedKind::Literal, _) => Simulated::Literal(humans::Literal::new(lit)),
        (SimulatedKind::Pedagogic, Some(sol)) => Simulated::Pedagogic(humans::Equilibrium::new(sol, lit)),
        (SimulatedKind::Pedagogic, None) => return Err(SpecError::MissingEquilibrium),
        (SimulatedKind::Uniform, _) => Simulated::Uniform(humans::Uniform),
    })
}
