//! The literal human of the "standard IRL" baseline.

use super::Rationality;
use crate::error::{Error, Result};
use crate::game::{ActionPair, Tables};
use crate::tol;

/// The literal human: she acts as if the robot already knew θ.
///
/// `π_lit,t(a_H | s, a_R; θ) ∝ exp(β·Q_lit,t(s, a_H, a_R; θ))`, where `Q_lit` is the
/// time-indexed Q of the full-information team game for θ:
///
/// - `Q_lit,t(s, a_H, a_R; θ) = r(s, a_H, a_R; θ) + γ·Σ_s' T(s' | s, a_H, a_R)·V_lit,t+1(s'; θ)`,
/// - `V_lit,t(s; θ) = max_aR Σ_aH π_lit,t(a_H | s, a_R; θ)·Q_lit,t(s, a_H, a_R; θ)`,
///
/// with `V_lit = 0` at the horizon and in terminal states: the robot is optimal for θ and
/// the human Boltzmann with the same β in later turns. The policy does not depend on the
/// robot's belief, so under this model it is a fixed likelihood for eq. 2.
///
/// # Example
/// ```
/// use cirl::{domains::CountChefWorld, game::CompiledGame, human::{LiteralHuman, Rationality}};
/// let game = CompiledGame::new(&CountChefWorld::table1()).unwrap();
/// let lit = LiteralHuman::new(game.tables(), Rationality::rational()).unwrap();
/// let s0 = game.tables().initial_state();
/// // Every recipe is reachable in two turns by a team that knows θ.
/// assert_eq!(lit.value(0, s0), &[1.0, 1.0, 1.0, 1.0]);
/// assert_eq!((lit.horizon(), lit.rationality().is_rational()), (Some(2), true));
/// // Robot adds ingredient 0 (r = 1): for recipe (0,2,1) the human cannot save the dish,
/// // so she is indifferent; for (2,0,2) she adds 0 or 2 (uniform over the best).
/// let (pi, q) = (lit.policy(0, s0, 1), lit.q(0, s0, 1));
/// assert_eq!(pi.len(), 4 * 4); // |A_H| × |Θ|, entry h·|Θ| + θ
/// assert_eq!((pi[1 * 4 + 3], pi[3 * 4 + 3]), (0.5, 0.5));
/// assert_eq!(q[1 * 4 + 3], 1.0);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct LiteralHuman {
    rationality: Rationality,
    horizon: Option<usize>,
    num_objectives: usize,
    pair_offset: Vec<usize>,
    n_human: Vec<usize>,
    /// `policy[t][pair · |Θ| + θ]`, pairs as in [`Tables`]; one slice if stationary.
    policy: Vec<Vec<f64>>,
    q: Vec<Vec<f64>>,
    /// `value[t][s · |Θ| + θ]`, for `t ∈ 0..=horizon`; one slice if stationary.
    value: Vec<Vec<f64>>,
    /// Sweeps of value iteration for a stationary table (0 for a finite horizon).
    sweeps: usize,
}

impl LiteralHuman {
    /// Computes `π_lit`, `Q_lit` and `V_lit` by backward induction over the game's horizon.
    ///
    /// A game without a horizon (γ < 1) gets the stationary table: `V_lit` by value
    /// iteration until `max |ΔV| ≤` [`crate::tol::LITERAL_RESIDUAL`], and then the same
    /// `π_lit` at every turn.
    ///
    /// # Errors
    /// [`Error::NotConverged`] if the stationary iteration has not converged after
    /// [`crate::tol::LITERAL_MAX_SWEEPS`] sweeps (the Boltzmann operator is not always a
    /// contraction).
    ///
    /// # Example
    /// See [`LiteralHuman`] (finite horizon) and [`LiteralHuman::sweeps`] (stationary).
    pub fn new(tables: &Tables, rationality: Rationality) -> Result<Self> {
        let nt = tables.num_objectives();
        let ns = tables.num_states();
        let npairs = *tables.pair_offset.last().unwrap_or(&0);
        let mut out = Self {
            rationality,
            horizon: tables.horizon(),
            num_objectives: nt,
            pair_offset: tables.pair_offset.clone(),
            n_human: tables.n_human.clone(),
            policy: Vec::new(),
            q: Vec::new(),
            value: Vec::new(),
            sweeps: 0,
        };
        match tables.horizon() {
            Some(horizon) => {
                out.value = vec![vec![0.0; ns * nt]; horizon + 1];
                out.policy = vec![vec![0.0; npairs * nt]; horizon];
                out.q = vec![vec![0.0; npairs * nt]; horizon];
                for t in (0..horizon).rev() {
                    let (now, later) = out.value.split_at_mut(t + 1);
                    sweep(tables, rationality, &later[0], &mut out.q[t], &mut out.policy[t], &mut now[t]);
                }
            }
            None => {
                let (mut q, mut pi) = (vec![0.0; npairs * nt], vec![0.0; npairs * nt]);
                let (mut v, mut next) = (vec![0.0; ns * nt], vec![0.0; ns * nt]);
                let mut residual = f64::INFINITY;
                while residual > tol::LITERAL_RESIDUAL {
                    if out.sweeps == tol::LITERAL_MAX_SWEEPS {
                        return Err(Error::NotConverged {
                            what: "the stationary literal human's value iteration",
                            iterations: out.sweeps,
                            residual,
                        });
                    }
                    sweep(tables, rationality, &v, &mut q, &mut pi, &mut next);
                    residual = v.iter().zip(&next).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
                    std::mem::swap(&mut v, &mut next);
                    out.sweeps += 1;
                }
                out.value = vec![v];
                out.policy = vec![pi];
                out.q = vec![q];
            }
        }
        Ok(out)
    }

    fn block(&self, s: usize, r: usize) -> std::ops::Range<usize> {
        let nt = self.num_objectives;
        let base = (self.pair_offset[s] + r * self.n_human[s]) * nt;
        base..base + self.n_human[s] * nt
    }

    /// `π_lit,t(· | s, a_R = r; ·)` as an `|A_H(s)| × |Θ|` block in action-major order:
    /// entry `h·|Θ| + θ`.
    ///
    /// # Example
    /// See [`LiteralHuman`], whose example uses it.
    pub fn policy(&self, t: usize, s: usize, r: usize) -> &[f64] {
        &self.policy[t.min(self.policy.len() - 1)][self.block(s, r)]
    }

    /// `Q_lit,t(s, ·, a_R = r; ·)`, laid out as [`policy`](Self::policy).
    ///
    /// # Example
    /// See [`LiteralHuman`], whose example uses it.
    pub fn q(&self, t: usize, s: usize, r: usize) -> &[f64] {
        &self.q[t.min(self.q.len() - 1)][self.block(s, r)]
    }

    /// `V_lit,t(s; ·)`, one entry per objective (`t ≤ horizon`; zero at the horizon).
    ///
    /// # Example
    /// See [`LiteralHuman`], whose example uses it.
    pub fn value(&self, t: usize, s: usize) -> &[f64] {
        let nt = self.num_objectives;
        &self.value[t.min(self.value.len() - 1)][s * nt..(s + 1) * nt]
    }

    /// The β this table was computed with.
    ///
    /// # Example
    /// See [`LiteralHuman`], whose example uses it.
    pub fn rationality(&self) -> Rationality {
        self.rationality
    }

    /// The horizon this table covers, `None` for a stationary table.
    ///
    /// # Example
    /// See [`LiteralHuman`], whose example uses it.
    pub fn horizon(&self) -> Option<usize> {
        self.horizon
    }

    /// The value-iteration sweeps a stationary table took (0 for a finite horizon).
    ///
    /// # Example
    /// ```
    /// use cirl::{domains::CountChefWorld, game::CompiledGame, human::{LiteralHuman, Rationality}};
    /// let w = CountChefWorld::table1().with_discount(0.9, None).unwrap();
    /// let g = CompiledGame::new(&w).unwrap();
    /// let lit = LiteralHuman::new(g.tables(), Rationality::boltzmann(2.0).unwrap()).unwrap();
    /// assert_eq!(lit.horizon(), None);
    /// assert!(lit.sweeps() > 0);
    /// // A stationary table is the same at every turn.
    /// assert_eq!(lit.policy(0, 0, 0), lit.policy(7, 0, 0));
    /// ```
    pub fn sweeps(&self) -> usize {
        self.sweeps
    }
}

/// One backward step: `q`, `policy` and `v_now` from `v_next`, for every state.
fn sweep(
    tables: &Tables,
    rationality: Rationality,
    v_next: &[f64],
    q: &mut [f64],
    policy: &mut [f64],
    v_now: &mut [f64],
) {
    let nt = tables.num_objectives();
    let gamma = tables.discount();
    for s in 0..tables.num_states() {
        let (nr, nh) = (tables.n_robot[s], tables.n_human[s]);
        if tables.is_terminal(s) {
            v_now[s * nt..(s + 1) * nt].fill(0.0);
            continue;
        }
        for th in 0..nt {
            let mut best = f64::NEG_INFINITY;
            for r in 0..nr {
                let base = tables.pair_offset[s] + r * nh;
                for h in 0..nh {
                    let a = ActionPair { robot: r, human: h };
                    let (next, prob) = tables.transition(s, a);
                    let cont: f64 = next.iter().zip(prob).map(|(&sn, p)| p * v_next[sn * nt + th]).sum();
                    q[(base + h) * nt + th] = tables.reward(s, a)[th] + gamma * cont;
                }
                let (qt, pt) = (&*q, &mut *policy);
                rationality.policy_strided(nh, |h| qt[(base + h) * nt + th], |h, p| pt[(base + h) * nt + th] = p);
                let val: f64 = (0..nh).map(|h| pt[(base + h) * nt + th] * qt[(base + h) * nt + th]).sum();
                best = best.max(val);
            }
            v_now[s * nt + th] = best;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::game::{CirlGame, CompiledGame};

    /// Two turns on a line 0 → 1 → 2. The human chooses stay (0) or step (1); the robot
    /// only waits. θ = 0 is paid 1 for stepping from 0, θ = 1 for stepping from 1.
    struct Line;
    impl CirlGame for Line {
        type State = u8;
        type HumanAction = u8;
        type RobotAction = ();
        type Objective = u8;
        fn initial_state(&self) -> u8 {
            0
        }
        fn objectives(&self) -> Vec<u8> {
            vec![0, 1]
        }
        fn prior(&self) -> Vec<f64> {
            vec![0.5, 0.5]
        }
        fn human_actions(&self, _: &u8) -> Vec<u8> {
            vec![0, 1]
        }
        fn robot_actions(&self, _: &u8) -> Vec<()> {
            vec![()]
        }
        fn transition(&self, s: &u8, h: &u8, _: &()) -> Vec<(u8, f64)> {
            vec![((s + h).min(2), 1.0)]
        }
        fn reward(&self, s: &u8, h: &u8, _: &(), th: &u8) -> f64 {
            f64::from(u8::from(*h == 1 && s == th))
        }
        fn discount(&self) -> f64 {
            0.5
        }
        fn horizon(&self) -> Option<usize> {
            Some(2)
        }
    }

    #[test]
    fn backward_induction_by_hand() {
        let g = CompiledGame::new(&Line).unwrap();
        let (s0, s1) = (0, g.state_index(&1).unwrap());
        let lit = LiteralHuman::new(g.tables(), Rationality::boltzmann(1.0).unwrap()).unwrap();
        let e = std::f64::consts::E;
        // Last turn at state 1: θ = 1 has Q = (0, 1) → π(step) = e/(1+e), V = e/(1+e).
        let v1 = e / (1.0 + e);
        assert!((lit.value(1, s1)[1] - v1).abs() < 1e-15);
        assert!((lit.value(1, s1)[0]).abs() < 1e-15);
        // First turn at 0, θ = 1: staying leaves state 0, where θ = 1 can earn nothing in
        // the last turn (V_1(0; 1) = 0); stepping reaches 1 with V_1(1; 1) = v1.
        let q = lit.q(0, s0, 0);
        assert!(lit.value(1, s0)[1].abs() < 1e-15);
        assert!(q[1].abs() < 1e-15, "Q(stay; θ=1)");
        assert!((q[2 + 1] - 0.5 * v1).abs() < 1e-15, "Q(step; θ=1)");
        // θ = 0 is paid now for stepping: Q = (γ·V_1(0; 0), 1 + γ·V_1(1; 0)) = (0.5·v1, 1),
        // since at turn 1 in state 0 θ = 0 again steps with probability v1.
        assert!((q[0] - 0.5 * v1).abs() < 1e-15);
        assert!((q[2] - 1.0).abs() < 1e-15);
        // At the horizon the value is 0.
        assert_eq!(lit.value(2, s0), &[0.0, 0.0]);
        let pi = lit.policy(0, s0, 0);
        assert!((pi[0] + pi[2] - 1.0).abs() < 1e-15);
    }
}
