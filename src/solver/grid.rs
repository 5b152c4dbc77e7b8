//! Discretized belief-state value iteration (the paper's §3 method): the pedagogic backup
//! of eq. 4 at every point of a simplex grid, with interpolated continuation values.

use crate::belief::SimplexGrid;
use crate::error::{Error, Result};
use crate::game::{ActionPair, CirlGame, CompiledGame, Tables};
use crate::human::{LiteralHuman, Rationality};
use crate::pedagogic::{Backup, FixedPointOptions, Selection};
use crate::solver::HumanModel;

/// Value iteration over a grid of beliefs.
///
/// Per state `s` and grid point `g` it stores `V(s, g)[θ]`, the value for each true
/// objective of the robot's choice there and the human's fixed point. A backup at
/// `(s, g)` is exactly the belief-tree solver's node (eq. 4 with the same
/// [`Selection`] rule and fixed-point options, the first-action tie rule of eq. 3), except
/// that the continuation at a posterior `b'` is interpolated:
///
/// ```text
/// V_next(s', b')[θ] ≈ Σ_i λ_i(b')·V_next(s', g_i)[θ]      (Freudenthal weights, SimplexGrid)
/// ```
///
/// - With a horizon: backward steps `t = H−1, …, 0` from `V_H = 0`.
/// - Without one (γ < 1): Jacobi sweeps of a stationary `V` until the Bellman residual
///   `max_{s,g,θ} |V_k+1 − V_k|` is below the tolerance (or `max_sweeps`); the residual,
///   the sweeps and the fixed-point statistics are reported.
///
/// The root value is a one-step lookahead at the exact prior `(s0, b0)` (a backup there
/// with interpolated continuations), so `b0` need not be a grid point.
///
/// # Errors
/// From `solve`: the grid's errors ([`SimplexGrid::new`]) and those of
/// [`LiteralHuman::new`]. From the builders: [`Error::InvalidParameter`].
///
/// # Example
/// ```
/// use cirl::prelude::*;
/// use cirl::solver::GridSolver;
/// let game = CompiledGame::new(&ChefWorld::paper())?; // soup and salad, horizon 4
/// let beta = Rationality::boltzmann(5.0)?;
/// let exact = ExactSolver::pedagogic(beta).solve(&game)?.expected_value();
/// let grid = GridSolver::pedagogic(beta).with_resolution(32)?.solve(&game)?;
/// assert!((grid.expected_value() - exact).abs() < 1e-2);
/// # Ok::<(), cirl::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GridSolver {
    model: HumanModel,
    rationality: Rationality,
    selection: Selection,
    options: FixedPointOptions,
    resolution: usize,
    tolerance: f64,
    max_sweeps: usize,
}

/// What a grid solve did.
///
/// # Example
/// See [`GridSolution::stats`].
#[derive(Debug, Clone, Copy, Default, PartialEq)]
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

/// A decision at one `(t, s, b)`: the robot's action and the human's fixed point under it.
///
/// # Example
/// See [`GridSolution::decide`].
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct Decision {
    /// a_R*, a local index into `A_R(s)`.
    pub robot_action: usize,
    /// Σ_θ b(θ) Σ_aH π·Q for every robot action (eq. 3's objective).
    pub robot_values: Vec<f64>,
    /// The human's policy under a_R*, laid out `h·|Θ| + θ`.
    pub policy: Vec<f64>,
    /// The value per true objective.
    pub values: Vec<f64>,
    /// `Σ_θ b(θ)·values[θ]`.
    pub expected: f64,
}

/// The grid values of [`GridSolver`].
///
/// # Example
/// See [`GridSolver`].
#[derive(Debug, Clone, PartialEq)]
pub struct GridSolution {
    solver: GridSolver,
    grid: SimplexGrid,
    literal: Option<LiteralHuman>,
    /// `layers[t][(s·|G| + g)·|Θ| + θ]`; one layer if stationary; `layers[H]` = 0.
    layers: Vec<Vec<f64>>,
    horizon: Option<usize>,
    root: Option<Decision>,
    nt: usize,
    stats: GridStats,
}

impl GridSolver {
    /// The solver for a pedagogic human: resolution 8, payoff-dominant selection, the
    /// default fixed-point options, residual tolerance 1e-9, 100 000 sweeps.
    ///
    /// # Example
    /// See [`GridSolver`].
    pub fn pedagogic(rationality: Rationality) -> Self {
        Self::new(HumanModel::Pedagogic, rationality)
    }

    /// The solver for the literal human (π_lit as the likelihood).
    ///
    /// # Example
    /// ```
    /// use cirl::prelude::*;
    /// use cirl::solver::GridSolver;
    /// let game = CompiledGame::new(&CountChefWorld::table1())?;
    /// let sol = GridSolver::literal(Rationality::rational()).with_resolution(16)?.solve(&game)?;
    /// assert!((sol.expected_value() - 17.0 / 24.0).abs() < 1e-12); // the tree's value, 17/24
    /// # Ok::<(), cirl::Error>(())
    /// ```
    pub fn literal(rationality: Rationality) -> Self {
        Self::new(HumanModel::Literal, rationality)
    }

    /// The solver for a human model, with the defaults of [`GridSolver::pedagogic`].
    ///
    /// # Example
    /// ```
    /// use cirl::{human::Rationality, solver::{GridSolver, HumanModel}};
    /// assert_eq!(GridSolver::new(HumanModel::Literal, Rationality::rational()), GridSolver::literal(Rationality::rational()));
    /// ```
    pub fn new(model: HumanModel, rationality: Rationality) -> Self {
        Self {
            model,
            rationality,
            selection: Selection::default(),
            options: FixedPointOptions::default(),
            resolution: 8,
            tolerance: 1e-9,
            max_sweeps: 100_000,
        }
    }

    /// The grid resolution `k` (beliefs in multiples of `1/k`).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for `k = 0`.
    ///
    /// # Example
    /// See [`GridSolver`].
    pub fn with_resolution(mut self, k: usize) -> Result<Self> {
        crate::prob::check_resolution(k)?;
        self.resolution = k;
        Ok(self)
    }

    /// The equilibrium selection at every grid point.
    ///
    /// # Example
    /// ```
    /// use cirl::{human::Rationality, pedagogic::Selection, solver::GridSolver};
    /// let _ = GridSolver::pedagogic(Rationality::rational()).with_selection(Selection::LiteralStart);
    /// ```
    pub fn with_selection(mut self, selection: Selection) -> Self {
        self.selection = selection;
        self
    }

    /// The fixed-point options of eq. 4.
    ///
    /// # Errors
    /// Those of [`Backup::with_options`].
    ///
    /// # Example
    /// ```
    /// use cirl::{human::Rationality, pedagogic::FixedPointOptions, solver::GridSolver};
    /// let o = FixedPointOptions { tolerance: 1e-10, max_iterations: 100 };
    /// assert!(GridSolver::pedagogic(Rationality::rational()).with_fixed_point(o).is_ok());
    /// ```
    pub fn with_fixed_point(mut self, options: FixedPointOptions) -> Result<Self> {
        Backup::new(self.rationality, 1.0)?.with_options(options)?;
        self.options = options;
        Ok(self)
    }

    /// The Bellman-residual tolerance and the sweep limit for infinite horizons.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] unless `tolerance` is finite and > 0 and
    /// `max_sweeps ≥ 1`.
    ///
    /// # Example
    /// ```
    /// use cirl::{human::Rationality, solver::GridSolver};
    /// assert!(GridSolver::pedagogic(Rationality::rational()).with_tolerance(0.0, 10).is_err());
    /// ```
    pub fn with_tolerance(mut self, tolerance: f64, max_sweeps: usize) -> Result<Self> {
        crate::prob::check_sweeps(tolerance, max_sweeps)?;
        self.tolerance = tolerance;
        self.max_sweeps = max_sweeps;
        Ok(self)
    }

    /// Solves a compiled game. See [`GridSolver`] for the errors.
    ///
    /// # Example
    /// See [`GridSolver`].
    pub fn solve<G: CirlGame>(&self, game: &CompiledGame<G>) -> Result<GridSolution> {
        self.solve_tables(game.tables())
    }

    /// Solves a game given as tables; without a horizon, the discounted infinite-horizon
    /// game. See [`GridSolver`] for the errors.
    ///
    /// # Example
    /// ```
    /// use cirl::prelude::*;
    /// use cirl::solver::GridSolver;
    /// let w = ChefWorld::paper().with_discount(0.9)?;
    /// let t = CompiledGame::new(&w)?.tables().with_horizon(None)?;
    /// let sol = GridSolver::pedagogic(Rationality::rational()).solve_tables(&t)?;
    /// let stats = sol.stats();
    /// assert!(stats.converged && stats.residual.unwrap() < 1e-9);
    /// // Rational: salad takes two turns (γ) and soup three (γ², the robot toasts after slicing).
    /// assert!((sol.expected_value() - (0.9 + 0.81) / 2.0).abs() < 1e-9);
    /// # Ok::<(), cirl::Error>(())
    /// ```
    pub fn solve_tables(&self, tables: &Tables) -> Result<GridSolution> {
        let nt = tables.num_objectives();
        let grid = SimplexGrid::new(nt, self.resolution)?;
        let needs_literal = self.model == HumanModel::Literal || self.selection != Selection::UniformStart;
        let literal = if needs_literal { Some(LiteralHuman::new(tables, self.rationality)?) } else { None };
        let backup = Backup::new(self.rationality, tables.discount())?
            .with_selection(self.selection)
            .with_options(self.options)?;
        let mut sol = GridSolution {
            solver: *self,
            grid,
            literal,
            layers: Vec::new(),
            horizon: tables.horizon(),
            root: None,
            nt,
            stats: GridStats::default(),
        };
        sol.stats.grid_points = sol.grid.len();
        let ns = tables.num_states();
        let width = sol.grid.len() * nt;
        let states: Vec<usize> = (0..ns).filter(|&s| !tables.is_terminal(s)).collect();
        match tables.horizon() {
            Some(h) => {
                sol.layers = vec![vec![0.0; ns * width]; h + 1];
                for t in (0..h).rev() {
                    let (layer, counts) = sol.sweep(tables, &backup, t, &states, &sol.layers[t + 1])?;
                    sol.layers[t] = layer;
                    sol.count(counts);
                }
                sol.stats.sweeps = h;
                sol.stats.converged = true;
            }
            None => {
                let mut v = vec![0.0; ns * width];
                let mut residual = f64::INFINITY;
                while sol.stats.sweeps < self.max_sweeps && residual >= self.tolerance {
                    let (next, counts) = sol.sweep(tables, &backup, 0, &states, &v)?;
                    sol.count(counts);
                    residual = v.iter().zip(&next).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
                    v = next;
                    sol.stats.sweeps += 1;
                }
                sol.layers = vec![v];
                sol.stats.residual = Some(residual);
                sol.stats.converged = residual < self.tolerance;
            }
        }
        let s0 = tables.initial_state();
        if !tables.is_terminal(s0) {
            let (d, _) = sol.backup_at(tables, &backup, 0, s0, tables.prior(), sol.next_layer(0));
            sol.root = Some(d);
        }
        Ok(sol)
    }
}

impl GridSolution {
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
        tables: &Tables,
        backup: &Backup,
        t: usize,
        states: &[usize],
        next: &[f64],
    ) -> Result<(Vec<f64>, (usize, usize, usize))> {
        let (nt, ng) = (self.nt, self.grid.len());
        let this = self;
        let per_state = crate::solver::map_states(states, |s| {
            let mut out = Vec::with_capacity(ng * nt);
            let mut fp_stats = (0, 0, 0);
            for g in 0..ng {
                let (d, (runs, it, nc)) = this.backup_at(tables, backup, t, s, this.grid.point(g), next);
                out.extend_from_slice(&d.values);
                fp_stats = (fp_stats.0 + runs, fp_stats.1 + it, fp_stats.2 + nc);
            }
            Ok((out, fp_stats))
        })?;
        let mut layer = vec![0.0; tables.num_states() * ng * nt];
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
    /// the fixed-point statistics (runs, iterations, non-converged runs).
    fn backup_at(
        &self,
        tables: &Tables,
        backup: &Backup,
        t: usize,
        s: usize,
        b: &[f64],
        next: &[f64],
    ) -> (Decision, (usize, usize, usize)) {
        let (nt, ng) = (self.nt, self.grid.len());
        let width = ng * nt;
        let last = self.horizon.is_some_and(|h| t + 1 >= h);
        let mut weights = Vec::with_capacity(nt);
        let nb =
            super::node_backup(tables, backup, self.solver.model, self.literal.as_ref(), t, s, b, |r, h, post, out| {
                out.fill(0.0);
                if last {
                    return;
                }
                let (states, probs) = tables.transition(s, ActionPair { robot: r, human: h });
                for (&sn, &p) in states.iter().zip(probs) {
                    if !tables.is_terminal(sn) {
                        self.grid.add_interpolated(post, &next[sn * width..(sn + 1) * width], nt, p, &mut weights, out);
                    }
                }
            });
        let fp = nb.fixed_point;
        let d = Decision {
            robot_action: nb.robot_action,
            robot_values: nb.robot_values,
            policy: fp.policy,
            values: fp.value,
            expected: fp.expected,
        };
        (d, nb.counts)
    }

    /// The decision at `(t, s, b)`: the lookahead backup at the exact belief `b` with
    /// interpolated continuations (what a robot reading this solution does online).
    /// Stationary solutions ignore `t`.
    ///
    /// # Errors
    /// [`Error::LengthMismatch`] if `b` or `tables` do not fit the solution;
    /// [`Error::OutsideStateSpace`] for a terminal or out-of-range state or a turn at or
    /// past the horizon; the distribution errors for a `b` that is not one.
    ///
    /// # Example
    /// ```
    /// use cirl::prelude::*;
    /// use cirl::solver::GridSolver;
    /// let game = CompiledGame::new(&CountChefWorld::table1())?;
    /// let t = game.tables();
    /// let sol = GridSolver::pedagogic(Rationality::rational()).solve(&game)?;
    /// let d = sol.decide(t, 0, t.initial_state(), &[0.25; 4])?;
    /// assert_eq!(d.robot_action, sol.root().unwrap().robot_action);
    /// assert!(sol.decide(t, 0, t.initial_state(), &[1.0]).is_err());
    /// # Ok::<(), cirl::Error>(())
    /// ```
    pub fn decide(&self, tables: &Tables, t: usize, s: usize, b: &[f64]) -> Result<Decision> {
        if tables.num_objectives() != self.nt {
            return Err(Error::LengthMismatch {
                what: "game objectives",
                expected: self.nt,
                found: tables.num_objectives(),
            });
        }
        tables.check_point("decision point", t, s, b, self.horizon)?;
        if self.layers[0].len() != tables.num_states() * self.grid.len() * self.nt {
            return Err(crate::game::outside("decision point", t, s));
        }
        let backup = Backup::new(self.solver.rationality, tables.discount())?
            .with_selection(self.solver.selection)
            .with_options(self.solver.options)?;
        Ok(self.backup_at(tables, &backup, t, s, b, self.next_layer(t)).0)
    }

    /// The interpolated value per objective at `(t, s, b)`: `Σ_i λ_i(b)·V(t, s, g_i)`
    /// (zeros at terminal states and from the horizon on).
    ///
    /// # Example
    /// ```
    /// use cirl::prelude::*;
    /// use cirl::solver::GridSolver;
    /// let game = CompiledGame::new(&CountChefWorld::table1())?;
    /// let sol = GridSolver::pedagogic(Rationality::rational()).solve(&game)?;
    /// let s0 = game.tables().initial_state();
    /// let v = sol.interpolated(0, s0, &[0.25; 4]);
    /// assert!((v.iter().sum::<f64>() / 4.0 - sol.expected_value()).abs() < 1e-12);
    /// # Ok::<(), cirl::Error>(())
    /// ```
    pub fn interpolated(&self, t: usize, s: usize, b: &[f64]) -> Vec<f64> {
        let width = self.grid.len() * self.nt;
        let layer = match self.horizon {
            Some(h) if t >= h => return vec![0.0; self.nt],
            Some(_) => &self.layers[t],
            None => &self.layers[0],
        };
        let mut out = vec![0.0; self.nt];
        if (s + 1) * width <= layer.len() {
            let mut w = Vec::new();
            self.grid.add_interpolated(b, &layer[s * width..(s + 1) * width], self.nt, 1.0, &mut w, &mut out);
        }
        out
    }

    /// The root decision at `(0, s0, b0)`, if `s0` is not terminal.
    ///
    /// # Example
    /// See [`GridSolution::decide`].
    pub fn root(&self) -> Option<&Decision> {
        self.root.as_ref()
    }

    /// The root value per true objective (zeros if `s0` is terminal).
    ///
    /// # Example
    /// ```
    /// use cirl::prelude::*;
    /// use cirl::solver::GridSolver;
    /// let game = CompiledGame::new(&CountChefWorld::table1())?;
    /// let sol = GridSolver::pedagogic(Rationality::rational()).solve(&game)?;
    /// assert!(sol.values().iter().all(|v| (v - 1.0).abs() < 1e-12));
    /// # Ok::<(), cirl::Error>(())
    /// ```
    pub fn values(&self) -> Vec<f64> {
        self.root.as_ref().map_or_else(|| vec![0.0; self.nt], |d| d.values.clone())
    }

    /// `Σ_θ b0(θ)·values[θ]`, the lookahead value at the prior.
    ///
    /// # Example
    /// See [`GridSolver`].
    pub fn expected_value(&self) -> f64 {
        self.root.as_ref().map_or(0.0, |d| d.expected)
    }

    /// The grid.
    ///
    /// # Example
    /// ```
    /// use cirl::prelude::*;
    /// use cirl::solver::GridSolver;
    /// let game = CompiledGame::new(&ChefWorld::paper())?;
    /// let sol = GridSolver::pedagogic(Rationality::rational()).with_resolution(4)?.solve(&game)?;
    /// assert_eq!(sol.grid().len(), 5);
    /// # Ok::<(), cirl::Error>(())
    /// ```
    pub fn grid(&self) -> &SimplexGrid {
        &self.grid
    }

    /// The horizon, `None` for a stationary solution.
    ///
    /// # Example
    /// See [`GridSolver::solve_tables`].
    pub fn horizon(&self) -> Option<usize> {
        self.horizon
    }

    /// Sweeps, residual and fixed-point statistics.
    ///
    /// # Example
    /// ```
    /// use cirl::prelude::*;
    /// use cirl::solver::GridSolver;
    /// let game = CompiledGame::new(&ChefWorld::paper())?;
    /// let s = GridSolver::pedagogic(Rationality::boltzmann(5.0)?).solve(&game)?.stats();
    /// assert_eq!((s.sweeps, s.residual, s.converged), (4, None, true));
    /// assert!(s.fixed_point_iterations >= s.fixed_point_runs);
    /// # Ok::<(), cirl::Error>(())
    /// ```
    pub fn stats(&self) -> GridStats {
        self.stats
    }
}
