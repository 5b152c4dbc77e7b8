//! The last turn in closed form, for the belief-tree and belief-grid solvers.
//!
//! At the last turn `t = H − 1` the continuation is zero, so `Q(π) = r` whatever `π`: the
//! fixed point of eq. 4 is the choice rule applied to `r` (for the literal model, `Q` is
//! `r` under π_lit), the same at every belief. A node's value is then
//! `V(s, b) = v_{a_R*(b)}` with `a_R*(b) = argmax_{a_R} b·v_{a_R}` (eq. 3, first-action
//! tie rule) over |A_R(s)| fixed vectors `v_{a_R}[θ] = Σ_aH π(a_H | θ)·r(a_H; θ)`. This
//! module runs the fixed points once per state and reads every last-turn value from
//! them: the numbers are those a backup at `b` computes ([`LastStage`]), with no node or
//! memo entry per belief.

use nalgebra::DVector;

use super::{NodeBackup, Point};
use crate::error::Result;
use crate::human::HumanKind;
use crate::limits::SharedMeter;
use crate::pedagogic::LastStage;
use crate::robot;

/// `(runs, iterations, non-converged runs)` of fixed points.
pub(crate) type Counts = (usize, usize, usize);

/// One state's last-turn fixed points, and their values laid out flat for the lookups.
#[derive(Debug, Clone)]
struct StateLast {
    /// Per robot action, the stage's fixed points.
    stages: Vec<LastStage>,
    /// Per robot action, per candidate fixed point, `v[θ]`: |Θ| numbers each.
    flat: Vec<f64>,
    /// Per robot action, its first candidate's index in `flat` (in |Θ| units) and whether
    /// the payoff-dominant selection compares a second one.
    first: Vec<(usize, bool)>,
}

impl StateLast {
    /// Lays out the stages' values for [`LastTurn::value`], dropping what cannot change a
    /// lookup: a uniform-start candidate equal to its literal-start one bit for bit (never
    /// preferred), and a robot action whose candidates repeat an earlier action's bit for
    /// bit (its expected value always equals the earlier one's, and the first action wins
    /// ties).
    fn new(stages: Vec<LastStage>) -> Self {
        let nt = stages.first().map_or(1, |st| st.value(0).len()).max(1);
        let bits = |v: &DVector<f64>| v.iter().map(|x| x.to_bits()).collect::<Vec<u64>>();
        let (mut flat, mut first) = (Vec::new(), Vec::with_capacity(stages.len()));
        let mut seen: Vec<(Vec<u64>, Option<Vec<u64>>)> = Vec::new();
        for st in &stages {
            let lit = bits(st.value(0));
            let uni = (st.candidates() == 2).then(|| bits(st.value(1))).filter(|u| *u != lit);
            let key = (lit, uni);
            if seen.contains(&key) {
                continue;
            }
            first.push((flat.len() / nt, key.1.is_some()));
            flat.extend_from_slice(st.value(0).as_slice());
            if key.1.is_some() {
                flat.extend_from_slice(st.value(1).as_slice());
            }
            seen.push(key);
        }
        Self { stages, flat, first }
    }
}

/// The last-turn fixed points of every state, computed on first use.
#[derive(Debug, Clone, Default)]
pub(crate) struct LastTurn {
    /// Per state, once computed.
    states: Vec<Option<StateLast>>,
    /// `(runs, iterations, non-converged runs)` of the fixed points run so far.
    pub(crate) counts: Counts,
    /// Values read in closed form, counting those a backup skipped because a repeated
    /// stage or row gave them (the solver counts a backup's reads by its evaluations).
    pub(crate) evaluations: u64,
    /// Values read in closed form here (for the tests: without repeats, `evaluations`).
    #[cfg(test)]
    pub(crate) reads: u64,
}

impl LastTurn {
    /// For a game with `ns` states.
    pub(crate) fn new(ns: usize) -> Self {
        Self { states: vec![None; ns], ..Self::default() }
    }

    /// The stages of `p.s` at turn `p.t`, run now if they are not yet; their `Q`
    /// evaluations go to `work`.
    fn stages(&mut self, p: &Point<'_>, work: &SharedMeter) -> Result<&[LastStage]> {
        let s = p.s;
        if self.states[s].is_none() {
            let (stages, counts) = state_stages(p, &mut |n| work.add(n))?;
            self.counts = (self.counts.0 + counts.0, self.counts.1 + counts.1, self.counts.2 + counts.2);
            self.states[s] = Some(StateLast::new(stages));
        }
        self.states[s].as_ref().map(|st| st.stages.as_slice()).ok_or_else(crate::pedagogic::stalled)
    }

    /// `V(p.s, p.b)[θ]` at the last turn `p.t`, without allocating once the state's
    /// stages exist.
    pub(crate) fn value(&mut self, p: &Point<'_>, work: &SharedMeter) -> Result<&[f64]> {
        self.evaluations += 1;
        #[cfg(test)]
        {
            self.reads += 1;
        }
        self.stages(p, work)?;
        let st = self.states[p.s].as_ref().ok_or_else(crate::pedagogic::stalled)?;
        let nt = p.b.len();
        let v = |i: usize| &st.flat[i * nt..(i + 1) * nt];
        // LastStage::fixed_point's selection and robot::argmax_first over the flat values,
        // in one pass (prob::dot sums as nalgebra's dot does).
        let select = |&(i, two): &(usize, bool)| {
            let lit = crate::prob::dot(p.b, v(i));
            if two {
                let uni = crate::prob::dot(p.b, v(i + 1));
                if crate::pedagogic::prefers_uniform(lit, uni) {
                    return (i + 1, uni);
                }
            }
            (i, lit)
        };
        let (mut best, mut best_value) = select(&st.first[0]);
        for f in &st.first[1..] {
            let (i, e) = select(f);
            if e > best_value + crate::tol::ROBOT_TIE {
                (best, best_value) = (i, e);
            }
        }
        Ok(&st.flat[best * nt..(best + 1) * nt])
    }

    /// The full backup at `(p.t, p.s, p.b)`: the same robot action, robot values, fixed
    /// point and counts as [`super::node_backup`] there.
    pub(crate) fn backup(&mut self, p: &Point<'_>, work: &SharedMeter) -> Result<NodeBackup> {
        let stages = self.stages(p, work)?;
        Ok(backup_with(stages, p))
    }
}

/// Runs the last-turn fixed points of every robot action at `p.s` (turn `p.t`; `p.b` is
/// not used): the stages and their `(runs, iterations, non-converged runs)` (zero for the
/// literal model, as a node backup counts them). The `Q` evaluations they take go to
/// `work`, robot action by robot action (at least one each).
///
/// # Errors
/// The choice rule's; [`Error::NotConverged`] under strict options; [`Error::NonFinite`]
/// for a value that overflows.
pub(crate) fn state_stages(p: &Point<'_>, work: &mut crate::limits::Work<'_>) -> Result<(Vec<LastStage>, Counts)> {
    let (t, s) = (p.t, p.s);
    let nt = p.tables.num_objectives();
    let uniform = vec![1.0 / nt as f64; nt];
    let mut stages = Vec::with_capacity(p.tables.nr(s));
    let mut counts = (0, 0, 0);
    for r in 0..p.tables.nr(s) {
        let stage = p.stage(r, &uniform);
        let last = LastStage::new(p.backup, &stage, p.mode(&stage)?)?;
        let (runs, iterations, nonconverged) = last.counts();
        if p.kind != HumanKind::Literal {
            p.backup.check_runs(nonconverged, last.residual(), || format!("turn {t}, state {s}, robot action {r}"))?;
            counts = (counts.0 + runs, counts.1 + iterations, counts.2 + nonconverged);
        }
        work(iterations.max(1) as u64)?;
        crate::error::check_finite("a last-turn value", last.values(), || format!("turn {t}, state {s}"))?;
        stages.push(last);
    }
    Ok((stages, counts))
}

/// The backup at `(p.t, p.s, p.b)` from the state's last-turn stages.
pub(crate) fn backup_with(stages: &[LastStage], p: &Point<'_>) -> NodeBackup {
    let mut fixed_points: Vec<_> = stages.iter().map(|st| st.fixed_point(p.b)).collect();
    let robot_values = DVector::from_iterator(fixed_points.len(), fixed_points.iter().map(|fp| fp.expected));
    let robot_action = robot::argmax_first(robot_values.as_slice());
    let counts = if p.kind == HumanKind::Literal {
        (0, 0, 0)
    } else {
        fixed_points.iter().fold((0, 0, 0), |c, fp| (c.0 + fp.runs, c.1 + fp.iterations, c.2 + fp.nonconverged))
    };
    let fixed_point = fixed_points.swap_remove(robot_action);
    NodeBackup { robot_action, robot_values, fixed_point, counts, successor_reads: 0 }
}
