//! Discretized belief-state value iteration (the paper's §3 method): the pedagogic backup
//! of eq. 4 at every point of a simplex grid, with interpolated continuation values.

use std::sync::Arc;
use std::time::Instant;

use nalgebra::DVector;

use super::{Concept, Point, Run, Solver, SweepOptions, Termination};
use crate::belief::{Belief, SimplexGrid};
use crate::error::{Error, Result};
use crate::game::{Compiled, RobotActionId, StateId, Tables};
use crate::human::{HumanModel, LiteralHuman};
use crate::limits::{SharedMeter, Work, bytes, uncounted};
use crate::pedagogic::{Backup, EquilibriumOptions};
use crate::robot::{Decision, Policy};

/// Value iteration over a grid of beliefs; its solution concept is the equilibrium of
/// eq. 4 ([`Concept::Equilibrium`]) at every grid point.
///
/// Per state `s` and grid point `g` it stores `V(s, g)[θ]`, the value for each true
/// objective of the robot's choice there and the human's fixed point. A backup at
/// `(s, g)` is exactly the belief-tree solver's node (eq. 4 with the same
/// [`Selection`](crate::pedagogic::Selection) rule and fixed-point options, the
/// first-action tie rule of eq. 3), except that the continuation at a posterior `b'` is
/// interpolated:
///
/// ```text
/// V_next(s', b')[θ] ≈ Σ_i λ_i(b')·V_next(s', g_i)[θ]      (Freudenthal weights, SimplexGrid)
/// ```
///
/// - With a horizon: backward steps `t = H−1, …, 0` from `V_H = 0`.
/// - Without one (γ < 1): Jacobi sweeps of a stationary `V` until the Bellman residual
///   `max_{s,g,θ} |V_k+1 − V_k|` is below the tolerance (or the sweep limit); the residual,
///   the sweeps and the fixed-point statistics are reported ([`SweepOptions`]).
///
/// The root value is a one-step lookahead at the exact prior `(s0, b0)` (a backup there
/// with interpolated continuations), so `b0` need not be a grid point.
///
/// # Errors
/// From `solve`: the grid's errors ([`SimplexGrid::with_limits`]);
/// [`Error::BudgetExceeded`] if the value layers (`(H + 1)·|S|·points·|Θ|` numbers)
/// exceed the game's memory budget or the backups its work budget
/// ([`crate::limits`]: `states × robot actions × points × turns` evaluations of `Q(π)`
/// at least, checked up front, then every evaluation as it is done);
/// [`Error::NonFinite`] if a value overflows; those of
/// [`LiteralHuman::new`]; a choice rule whose output is not a distribution; and
/// [`Error::NotConverged`] under strict options. From the builders:
/// [`Error::InvalidParameter`].
///
/// # Example
/// ```
/// use cirl::prelude::*;
/// use cirl::solver::GridSolver;
/// let game = CompiledGame::new(&ChefWorld::paper())?; // soup and salad, horizon 4
/// let human = HumanModel::pedagogic(Boltzmann::new(5.0)?);
/// let exact = ExactSolver::new(human.clone()).solve(&game, Run::default())?.expected_value();
/// let grid = GridSolver::new(human).with_resolution(32)?.solve(&game, Run::default())?;
/// assert!((grid.expected_value() - exact).abs() < 1e-2);
/// # Ok::<(), cirl::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct GridSolver {
    human: HumanModel,
    equilibrium: EquilibriumOptions,
    resolution: usize,
    sweeps: SweepOptions,
}

/// What a grid solve did.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[non_exhaustive]
pub struct GridStats {
    /// Grid points per state.
    pub grid_points: usize,
    /// Backups over all states: the horizon, or the sweeps run.
    pub sweeps: usize,
    /// The last sweep's Bellman residual (infinite horizon only).
    pub residual: Option<f64>,
    /// Whether the residual fell below the tolerance (always true with a horizon).
    pub converged: bool,
    /// Fixed-point runs (one or two starts per grid point, state and robot action).
    pub fixed_point_runs: usize,
    /// Fixed-point iterations, summed.
    pub fixed_point_iterations: usize,
    /// Runs that did not converge within the fixed-point options.
    pub nonconverged_runs: usize,
}

/// The grid values of [`GridSolver`]; a [`Policy`] that decides by a lookahead backup at
/// the exact belief.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize), serde(try_from = "GridData"))]
pub struct GridSolution {
    tables: Arc<Tables>,
    human: HumanModel,
    equilibrium: EquilibriumOptions,
    grid: SimplexGrid,
    /// Recomputed from the tables, the human model and the equilibrium options when
    /// deserialized (within the tables' limits).
    #[cfg_attr(feature = "serde", serde(skip))]
    literal: Option<LiteralHuman>,
    /// `layers[t][(s·|G| + g)·|Θ| + θ]`; one layer if stationary; `layers[H]` = 0.
    layers: Vec<Vec<f64>>,
    horizon: Option<usize>,
    root: Option<Decision>,
    values: DVector<f64>,
    stats: GridStats,
    termination: Termination,
}

impl GridSolver {
    /// The solver for a human model: resolution 8, the default [`SweepOptions`].
    pub fn new(human: HumanModel) -> Self {
        Self { human, equilibrium: EquilibriumOptions::default(), resolution: 8, sweeps: SweepOptions::default() }
    }

    /// The grid resolution `k` (beliefs in multiples of `1/k`).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for `k = 0`.
    pub fn with_resolution(self, k: usize) -> Result<Self> {
        crate::prob::check_resolution(k)?;
        Ok(Self { resolution: k, ..self })
    }

    /// The sweep settings for infinite horizons.
    pub fn with_sweeps(self, sweeps: SweepOptions) -> Self {
        Self { sweeps, ..self }
    }

    /// The human model.
    pub fn human(&self) -> &HumanModel {
        &self.human
    }

    super::equilibrium_builders!();
}

impl Solver for GridSolver {
    type Output = GridSolution;

    /// Without a horizon, the discounted infinite-horizon game.
    fn solve<M: Compiled + ?Sized>(&self, game: &M, mut run: Run<'_>) -> Result<GridSolution> {
        let start = Instant::now();
        let tables = game.tables();
        let nt = tables.num_objectives();
        let limits = &run.limits_for(game);
        let observer = run.observer();
        let grid = SimplexGrid::with_limits(nt, self.resolution, limits)?;
        let ns = tables.num_states();
        let states: Vec<usize> = (0..ns).filter(|&s| !tables.terminal_at(s)).collect();
        // The value layers (H + 1 of them, or two for the sweeps) and the backups of one
        // sweep, before anything is allocated or run.
        let layers = tables.horizon().map_or(2.0, |h| h as f64 + 1.0);
        let floats = layers * ns as f64 * grid.len() as f64 * nt as f64;
        limits.check_memory("bytes of the belief grid's values", bytes::<f64>(floats))?;
        let per_sweep: f64 = states.iter().map(|&s| tables.nr(s) as f64).sum::<f64>() * grid.len() as f64;
        let sweeps = tables.horizon().map_or(1.0, |h| h as f64);
        limits.check_work("evaluations of Q(π) (grid solver)", per_sweep * sweeps)?;
        let work = SharedMeter::work(limits, "evaluations of Q(π) (grid solver)");
        let literal = super::literal_for(tables, &self.human, &self.equilibrium, limits)?;
        let backup = Backup::new(Arc::clone(self.human.rule()), self.equilibrium, tables.discount())?;
        let mut sol = GridSolution {
            tables: Arc::clone(tables),
            human: self.human.clone(),
            equilibrium: self.equilibrium,
            grid,
            literal,
            layers: Vec::new(),
            horizon: tables.horizon(),
            root: None,
            values: DVector::zeros(nt),
            stats: GridStats::default(),
            termination: Termination::backward(0, 0, 0),
        };
        sol.stats.grid_points = sol.grid.len();
        let width = sol.grid.len() * nt;
        match tables.horizon() {
            Some(h) => {
                sol.layers = vec![vec![0.0; ns * width]; h + 1];
                for t in (0..h).rev() {
                    let (layer, counts) = sol.sweep(&backup, t, &states, &sol.layers[t + 1], &work)?;
                    check_layer(&layer, || format!("turn {t}"))?;
                    sol.layers[t] = layer;
                    sol.count(counts);
                    super::report(observer, &super::progress("grid", "turns", (h - t) as u64, Some(h as u64), start))?;
                }
                sol.stats.sweeps = h;
                sol.stats.converged = true;
                sol.termination = Termination::backward(h, sol.stats.fixed_point_runs, sol.stats.nonconverged_runs);
            }
            None => {
                let mut v = vec![0.0; ns * width];
                let mut residual = f64::INFINITY;
                let (tolerance, max_sweeps) = (self.sweeps.tolerance(), self.sweeps.max_sweeps());
                while sol.stats.sweeps < max_sweeps && residual >= tolerance {
                    let (next, counts) = sol.sweep(&backup, 0, &states, &v, &work)?;
                    check_layer(&next, || format!("sweep {}", sol.stats.sweeps + 1))?;
                    sol.count(counts);
                    residual = v.iter().zip(&next).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
                    v = next;
                    sol.stats.sweeps += 1;
                    let p = super::progress("grid", "sweeps", sol.stats.sweeps as u64, Some(max_sweeps as u64), start);
                    super::report(observer, &p)?;
                }
                self.sweeps.check("the belief-grid value iteration", sol.stats.sweeps, residual)?;
                sol.layers = vec![v];
                sol.stats.residual = Some(residual);
                sol.stats.converged = residual < tolerance;
                let (runs, nonconverged) = (sol.stats.fixed_point_runs, sol.stats.nonconverged_runs);
                sol.termination =
                    Termination::sweeps(sol.stats.sweeps, residual, sol.stats.converged, runs, nonconverged);
            }
        }
        let s0 = tables.initial_state();
        if !tables.terminal_at(s0.index()) {
            let (d, _) =
                sol.backup_at(&backup, 0, s0.index(), tables.prior().as_slice(), sol.next_layer(0), &mut uncounted)?;
            check_layer(d.values.as_slice(), || "the root".to_string())?;
            sol.values = d.values.clone();
            sol.root = Some(d);
        }
        Ok(sol)
    }
}

/// [`Error::NonFinite`] for a layer of values with a NaN or an infinity.
fn check_layer(layer: &[f64], context: impl FnOnce() -> String) -> Result<()> {
    crate::error::check_finite("a grid value", layer.iter().copied(), context)
}

impl GridSolution {
    /// The decision point `(t, s, b)` of a backup.
    fn point<'a>(&'a self, backup: &'a Backup, t: usize, s: usize, b: &'a [f64]) -> Point<'a> {
        Point { tables: &self.tables, backup, kind: self.human.kind(), literal: self.literal.as_ref(), t, s, b }
    }

    fn next_layer(&self, t: usize) -> &[f64] {
        match self.horizon {
            Some(_) => &self.layers[(t + 1).min(self.layers.len() - 1)],
            None => &self.layers[0],
        }
    }

    /// One backup of every state's grid points at turn `t`, from the next layer; also
    /// returns the fixed-point statistics (runs, iterations, non-converged runs).
    fn sweep(
        &self,
        backup: &Backup,
        t: usize,
        states: &[usize],
        next: &[f64],
        work: &SharedMeter,
    ) -> Result<(Vec<f64>, (usize, usize, usize))> {
        let nt = self.tables.num_objectives();
        let ng = self.grid.len();
        let last = self.horizon.is_some_and(|h| t + 1 >= h);
        let per_state = super::map_states(states, |s| {
            let mut out = Vec::with_capacity(ng * nt);
            let mut fp_stats = (0, 0, 0);
            if last {
                // The last turn in closed form: the state's fixed points once, then every
                // grid point's value from them (super::last).
                let p = self.point(backup, t, s, &[]);
                let (stages, counts) = super::last::state_stages(&p, &mut |n| work.add(n))?;
                for g in 0..ng {
                    let nb = super::last::backup_with(&stages, &Point { b: self.grid.point_at(g), ..p });
                    out.extend_from_slice(nb.fixed_point.value.as_slice());
                }
                return Ok((out, counts));
            }
            for g in 0..ng {
                // Q evaluations are counted as they run: the fixed-point iterations, one
                // per robot action of the literal model.
                let point = self.grid.point_at(g);
                let (d, (runs, it, nc)) = self.backup_at(backup, t, s, point, next, &mut |n| work.add(n))?;
                out.extend_from_slice(d.values.as_slice());
                fp_stats = (fp_stats.0 + runs, fp_stats.1 + it, fp_stats.2 + nc);
            }
            Ok((out, fp_stats))
        })?;
        let mut layer = vec![0.0; self.tables.num_states() * ng * nt];
        let mut total = (0, 0, 0);
        for (&s, (vals, (runs, it, nc))) in states.iter().zip(per_state) {
            layer[s * ng * nt..(s + 1) * ng * nt].copy_from_slice(&vals);
            total = (total.0 + runs, total.1 + it, total.2 + nc);
        }
        Ok((layer, total))
    }

    fn count(&mut self, (runs, it, nc): (usize, usize, usize)) {
        self.stats.fixed_point_runs += runs;
        self.stats.fixed_point_iterations += it;
        self.stats.nonconverged_runs += nc;
    }

    /// The backup at `(t, s, b)` with continuations interpolated in `next`; also returns
    /// the fixed-point statistics (runs, iterations, non-converged runs). Its evaluations
    /// of `Q(π)` go to `work` as they run.
    fn backup_at(
        &self,
        backup: &Backup,
        t: usize,
        s: usize,
        b: &[f64],
        next: &[f64],
        work: &mut Work<'_>,
    ) -> Result<(Decision, (usize, usize, usize))> {
        let tables = &*self.tables;
        let nt = tables.num_objectives();
        let width = self.grid.len() * nt;
        let last = self.horizon.is_some_and(|h| t + 1 >= h);
        let mut weights = Vec::with_capacity(nt);
        let nb = if last {
            let p = self.point(backup, t, s, b);
            let (stages, _) = super::last::state_stages(&p, work)?;
            super::last::backup_with(&stages, &p)
        } else {
            // The continuation: the next layer interpolated at the posterior, per successor.
            let cont = |r: usize, h: usize, post: &[f64], out: &mut [f64]| {
                out.fill(0.0);
                let (states, probs) = tables.trans(s, r, h);
                for (&sn, &p) in states.iter().zip(probs) {
                    let i = sn.index();
                    if !tables.terminal_at(i) {
                        self.grid.add_interpolated(post, &next[i * width..(i + 1) * width], nt, p, &mut weights, out);
                    }
                }
                Ok(())
            };
            super::node_backup(tables, backup, self.human.kind(), self.literal.as_ref(), t, s, b, cont, work)?
        };
        let fp = nb.fixed_point;
        let d = Decision {
            belief: Belief::trusted(DVector::from_column_slice(b)),
            robot_action: RobotActionId::new(nb.robot_action),
            robot_values: nb.robot_values.iter().map(|&v| Some(v)).collect(),
            human_policy: fp.policy,
            values: fp.value,
            expected: fp.expected,
        };
        Ok((d, nb.counts))
    }

    /// The interpolated value per objective at `(t, s, b)`: `Σ_i λ_i(b)·V(t, s, g_i)`
    /// (zeros at terminal states and at the horizon).
    ///
    /// # Errors
    /// [`Error::IdOutOfRange`] for a state out of range or a turn past the horizon; the
    /// belief's length and distribution errors.
    ///
    /// # Example
    /// ```
    /// use cirl::prelude::*;
    /// use cirl::solver::GridSolver;
    /// let game = CompiledGame::new(&CountChefWorld::table1())?;
    /// let sol = GridSolver::new(HumanModel::pedagogic(Rational)).solve(&game, Run::default())?;
    /// let s0 = game.tables().initial_state();
    /// let uniform = Belief::uniform(4)?;
    /// let v = sol.interpolated(0, s0, &uniform)?;
    /// assert!((v.sum() / 4.0 - sol.expected_value()).abs() < 1e-12);
    /// assert!(sol.interpolated(0, cirl::game::StateId::new(999), &uniform).is_err());
    /// # Ok::<(), cirl::Error>(())
    /// ```
    pub fn interpolated(&self, t: usize, s: StateId, b: &Belief) -> Result<DVector<f64>> {
        let nt = self.tables.num_objectives();
        let si = self.tables.check_state(s)?;
        let mut w = Vec::new();
        self.grid.interpolate(b.as_slice(), &mut w)?;
        let width = self.grid.len() * nt;
        let layer = match self.horizon {
            Some(h) if t > h => return Err(Error::IdOutOfRange { what: "turn", index: t, len: h + 1 }),
            Some(_) => &self.layers[t],
            None => &self.layers[0],
        };
        let mut out = DVector::zeros(nt);
        for &(i, l) in &w {
            for (o, v) in out.iter_mut().zip(&layer[si * width + i * nt..si * width + (i + 1) * nt]) {
                *o += l * v;
            }
        }
        Ok(out)
    }

    /// The root decision at `(0, s0, b0)`, if `s0` is not terminal.
    pub fn root(&self) -> Option<&Decision> {
        self.root.as_ref()
    }

    /// The grid.
    ///
    /// # Example
    /// ```
    /// use cirl::prelude::*;
    /// use cirl::solver::GridSolver;
    /// let game = CompiledGame::new(&ChefWorld::paper())?;
    /// let sol = GridSolver::new(HumanModel::pedagogic(Rational)).with_resolution(4)?.solve(&game, Run::default())?;
    /// assert_eq!(sol.grid().len(), 5);
    /// # Ok::<(), cirl::Error>(())
    /// ```
    pub fn grid(&self) -> &SimplexGrid {
        &self.grid
    }

    /// The human model the grid was solved for.
    pub fn human(&self) -> &HumanModel {
        &self.human
    }

    /// Sweeps, residual and fixed-point statistics.
    ///
    /// # Example
    /// ```
    /// use cirl::prelude::*;
    /// use cirl::solver::GridSolver;
    /// let game = CompiledGame::new(&ChefWorld::paper())?;
    /// let s = GridSolver::new(HumanModel::pedagogic(Boltzmann::new(5.0)?)).solve(&game, Run::default())?.stats();
    /// assert_eq!((s.sweeps, s.residual, s.converged), (4, None, true));
    /// assert!(s.fixed_point_iterations >= s.fixed_point_runs);
    /// # Ok::<(), cirl::Error>(())
    /// ```
    pub fn stats(&self) -> GridStats {
        self.stats
    }
}

impl Policy for GridSolution {
    fn tables(&self) -> &Arc<Tables> {
        &self.tables
    }
    fn horizon(&self) -> Option<usize> {
        self.horizon
    }
    /// The lookahead backup at the exact belief `b` with interpolated continuations (what
    /// a robot reading this solution does online). Stationary solutions ignore `t`.
    ///
    /// # Errors
    /// [`Error::OutsideStateSpace`] for a terminal or out-of-range state or a turn at or
    /// past the horizon; the belief's length and distribution errors.
    fn decide(&self, t: usize, s: StateId, b: &Belief) -> Result<Decision> {
        self.tables.check_point("decision point", t, s, b.as_slice(), self.horizon)?;
        let backup = Backup::new(Arc::clone(self.human.rule()), self.equilibrium, self.tables.discount())?;
        Ok(self.backup_at(&backup, t, s.index(), b.as_slice(), self.next_layer(t), &mut uncounted)?.0)
    }
}

super::solution_fields!(GridSolution, Concept::Equilibrium);

/// The serialized form of a [`GridSolution`]; deserializing checks the layers' sizes and
/// recomputes the literal human's table (a deterministic function of the tables and the
/// human model).
#[cfg(feature = "serde")]
#[derive(serde::Deserialize)]
struct GridData {
    tables: Arc<Tables>,
    human: HumanModel,
    equilibrium: EquilibriumOptions,
    grid: SimplexGrid,
    layers: Vec<Vec<f64>>,
    horizon: Option<usize>,
    root: Option<Decision>,
    values: DVector<f64>,
    stats: GridStats,
    termination: Termination,
}

#[cfg(feature = "serde")]
impl TryFrom<GridData> for GridSolution {
    type Error = Error;
    fn try_from(d: GridData) -> Result<Self> {
        let nt = d.tables.num_objectives();
        crate::error::check_len("belief grid objectives", nt, d.grid.dim())?;
        let width = d.tables.num_states() * d.grid.len() * nt;
        let layers = d.horizon.map_or(1, |h| h + 1);
        crate::error::check_len("grid layers", layers, d.layers.len())?;
        if let Some(l) = d.layers.iter().find(|l| l.len() != width) {
            return Err(Error::LengthMismatch { what: "grid layer", expected: width, found: l.len() });
        }
        for l in &d.layers {
            crate::prob::check_finite("grid values", l)?;
        }
        crate::error::check_len("solution values", nt, d.values.len())?;
        if d.horizon != d.tables.horizon() {
            let (expected, found) = (d.tables.horizon().unwrap_or(0), d.horizon.unwrap_or(0));
            return Err(Error::LengthMismatch { what: "grid horizon", expected, found });
        }
        let literal = super::literal_for(&d.tables, &d.human, &d.equilibrium, &crate::limits::Limits::default())?;
        let GridData { tables, human, equilibrium, grid, layers, horizon, root, values, stats, termination } = d;
        Ok(Self { tables, human, equilibrium, grid, literal, layers, horizon, root, values, stats, termination })
    }
}
