//! Unit tests of the parent module.

use super::*;
use crate::game::Views;
use crate::game::{CirlGame, CompiledGame};
use crate::human::Boltzmann;

/// Two turns on a line 0 → 1 → 2. The human chooses stay (0) or step (1); the robot
/// only waits. θ = 0 is paid 1 for stepping from 0, θ = 1 for stepping from 1.
struct Line;
impl CirlGame for Line {
    type State = u8;
    type HumanAction = u8;
    type RobotAction = ();
    type Objective = u8;
    type Reward = f64;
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
    let (s0, s1) = (StateId::new(0), g.state_id(&1).unwrap());
    let r0 = RobotActionId::new(0);
    let lit = LiteralHuman::new(g.tables(), &Boltzmann::new(1.0).unwrap()).unwrap();
    let e = std::f64::consts::E;
    // Last turn at state 1: θ = 1 has Q = (0, 1) → π(step) = e/(1+e), V = e/(1+e).
    let v1 = e / (1.0 + e);
    assert!((lit.value(1, s1).unwrap()[1] - v1).abs() < 1e-15);
    assert!(lit.value(1, s1).unwrap()[0].abs() < 1e-15);
    // First turn at 0, θ = 1: staying leaves state 0, where θ = 1 can earn nothing in
    // the last turn (V_1(0; 1) = 0); stepping reaches 1 with V_1(1; 1) = v1.
    let q = lit.q(0, s0, r0).unwrap();
    assert!(lit.value(1, s0).unwrap()[1].abs() < 1e-15);
    assert!(q[(0, 1)].abs() < 1e-15, "Q(stay; θ=1)");
    assert!((q[(1, 1)] - 0.5 * v1).abs() < 1e-15, "Q(step; θ=1)");
    // θ = 0 is paid now for stepping: Q = (γ·V_1(0; 0), 1 + γ·V_1(1; 0)) = (0.5·v1, 1),
    // since at turn 1 in state 0 θ = 0 again steps with probability v1.
    assert!((q[(0, 0)] - 0.5 * v1).abs() < 1e-15);
    assert!((q[(1, 0)] - 1.0).abs() < 1e-15);
    // At the horizon the value is 0; past it there is no table.
    assert_eq!(lit.value(2, s0).unwrap().as_slice(), &[0.0, 0.0]);
    assert!(matches!(lit.value(3, s0), Err(Error::IdOutOfRange { what: "turn", .. })));
    let pi = lit.policy(0, s0, r0).unwrap();
    assert!((pi.column(0).sum() - 1.0).abs() < 1e-15);
    assert!(matches!(lit.policy(0, StateId::new(9), r0), Err(Error::IdOutOfRange { what: "state", .. })));
    assert!(matches!(lit.policy(0, s0, RobotActionId::new(1)), Err(Error::IdOutOfRange { .. })));
}

#[test]
fn team_optimal_by_hand() {
    let g = CompiledGame::new(&Line).unwrap();
    let (s0, s1) = (StateId::new(0), g.state_id(&1).unwrap());
    let r0 = RobotActionId::new(0);
    let lit = LiteralHuman::team_optimal(g.tables(), &Boltzmann::new(1.0).unwrap(), 0.9).unwrap();
    assert_eq!(lit.model(), LiteralModel::TeamOptimal { discount: 0.9 });
    // θ = 1 is paid for stepping from 1: V*(1; 1) = 1, and from 0 one step later,
    // V*(0; 1) = γ_H·1 (staying forever earns nothing, whatever the game's horizon).
    assert!((lit.value(0, s1).unwrap()[1] - 1.0).abs() < 1e-15);
    assert!((lit.value(0, s0).unwrap()[1] - 0.9).abs() < 1e-15);
    // θ = 0: stepping from 0 pays 1 now; staying defers it: Q* = (γ_H·1, 1).
    let q = lit.q(0, s0, r0).unwrap();
    assert!((q[(0, 0)] - 0.9).abs() < 1e-15 && (q[(1, 0)] - 1.0).abs() < 1e-15);
    // The Boltzmann policy of Q*, the same at both turns.
    let e = (1.0f64).exp();
    let want = e / (e + (0.9f64).exp());
    let pi = lit.policy(1, s0, r0).unwrap();
    assert!((pi[(1, 0)] - want).abs() < 1e-15, "{}", pi[(1, 0)]);
    assert_eq!(lit.policy(0, s0, r0).unwrap(), pi);
    assert!(lit.sweeps() > 1);
    // The time-indexed human differs: at the last turn from 0, θ = 1 cannot earn.
    let t = LiteralHuman::new(g.tables(), &Boltzmann::new(1.0).unwrap()).unwrap();
    assert!((t.policy(1, s0, r0).unwrap()[(1, 1)] - 0.5).abs() < 1e-15);
    assert!(lit.policy(1, s0, r0).unwrap()[(1, 1)] > 0.5);
    // γ_H must be in [0, 1).
    for d in [1.0, -0.1, f64::NAN, f64::INFINITY] {
        let err = LiteralHuman::team_optimal(g.tables(), &Boltzmann::new(1.0).unwrap(), d).unwrap_err();
        assert!(matches!(err, Error::InvalidParameter { name: "literal discount", .. }), "{err}");
    }
    // γ_H = 0 is the myopic human: Q* = r.
    let myopic = LiteralHuman::team_optimal(g.tables(), &Boltzmann::new(1.0).unwrap(), 0.0).unwrap();
    assert!(myopic.q(0, s0, r0).unwrap()[(0, 1)].abs() < 1e-15);
}

#[test]
fn value_iteration_counts_on_the_work_budget() {
    use crate::limits::Limits;
    let w = crate::domains::CountChefWorld::table1().with_discount(0.9, None).unwrap();
    let g = CompiledGame::new(&w).unwrap();
    let small = g.clone().with_limits(Limits::default().with_work(100).unwrap());
    let b = Boltzmann::new(2.0).unwrap();
    for e in [
        LiteralHuman::new_in(small.tables(), &b, small.limits()).unwrap_err(),
        LiteralHuman::team_optimal_in(small.tables(), &b, 0.95, small.limits()).unwrap_err(),
    ] {
        assert!(matches!(e, Error::BudgetExceeded { .. }), "{e}");
    }
    // Within the default budget both converge.
    assert!(LiteralHuman::new(g.tables(), &b).unwrap().sweeps() > 1);
    assert!(LiteralHuman::team_optimal(g.tables(), &b, 0.95).unwrap().sweeps() > 1);
}

#[test]
fn the_lazy_table_is_the_eager_table_bit_for_bit() {
    use crate::domains::CountChefWorld;
    use crate::human::Rational;
    use std::sync::Arc;
    let games = [
        CountChefWorld::table1(),
        CountChefWorld::new(3, 2, vec![vec![2, 0, 2], vec![0, 2, 1], vec![1, 1, 1]], 3).unwrap(),
        CountChefWorld::new(3, 1, vec![vec![1, 0, 1], vec![0, 1, 1]], 3).unwrap().with_discount(0.9, Some(3)).unwrap(),
    ];
    let rules: [Arc<dyn ChoiceRule>; 2] = [Arc::new(Boltzmann::new(2.5).unwrap()), Arc::new(Rational)];
    for w in &games {
        let g = CompiledGame::new(w).unwrap();
        let t = g.tables();
        for rule in &rules {
            let eager = LiteralHuman::new(t, rule.as_ref()).unwrap();
            let lazy = LazyLiteral::new(t, rule.clone(), &Limits::default()).unwrap();
            let source = LiteralSource::Lazy(&lazy, t);
            // Ask from the last turn first, then the rest: any order gives the same blocks.
            for turn in (0..t.horizon().unwrap()).rev() {
                for s in (0..t.num_states()).filter(|&s| !t.terminal_at(s)) {
                    for r in 0..t.nr(s) {
                        let bits = |x: &[f64]| x.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
                        assert_eq!(
                            bits(source.policy_block(turn, s, r).unwrap()),
                            bits(eager.policy_block(turn, s, r))
                        );
                        assert_eq!(bits(source.q_block(turn, s, r).unwrap()), bits(eager.q_block(turn, s, r)));
                    }
                }
            }
        }
    }
    // A table for a game without a horizon is refused (POMCP computes it eagerly).
    let g = CompiledGame::new(&CountChefWorld::table1().with_discount(0.9, None).unwrap()).unwrap();
    assert!(matches!(
        LazyLiteral::new(g.tables(), rules[1].clone(), &Limits::default()),
        Err(Error::MissingHorizon { .. })
    ));
}

#[test]
fn the_lazy_table_computes_only_what_is_asked_from_the_root() {
    use crate::domains::CountChefWorld;
    use std::sync::Arc;
    let g = CompiledGame::new(&CountChefWorld::table1()).unwrap();
    let t = g.tables();
    let lazy = LazyLiteral::new(t, Arc::new(Boltzmann::new(5.0).unwrap()), &Limits::default()).unwrap();
    let s0 = t.initial_state().index();
    LiteralSource::Lazy(&lazy, t).policy_block(0, s0, 0).unwrap();
    let done = lazy.cells.iter().filter(|c| c.get().is_some()).count();
    // The root at turn 0 and its successors at turn 1: not the 28 × 2 (t, s) pairs.
    let successors: std::collections::BTreeSet<usize> = (0..t.nr(s0))
        .flat_map(|r| (0..t.nh(s0)).flat_map(move |h| t.trans(s0, r, h).0.iter().map(|n| n.index())))
        .filter(|&n| !t.terminal_at(n))
        .collect();
    assert_eq!(done, 1 + successors.len());
    assert!(done < 2 * t.num_states());
}
