//! A game's reward type: integer points, `f32` and `f64` compile to the same tables as the
//! `f64` rewards they convert to, and a value that does not convert is a typed error.

mod common;

use cirl::Error;
use cirl::domains::CountChefWorld;
use cirl::game::{CirlGame, CompiledGame};
use cirl::num_traits::ToPrimitive;
use cirl::prelude::{Solution, Solver};
use cirl::solver::ExactSolver;
use cirl::solver::Run;
use common::{Toy, pedagogic};

/// `game` with every reward mapped to another type by `to`.
struct Mapped<G, F>(G, F);

impl<G: CirlGame<Reward = f64>, R: ToPrimitive + std::fmt::Debug, F: Fn(f64) -> R> CirlGame for Mapped<G, F> {
    type State = G::State;
    type HumanAction = G::HumanAction;
    type RobotAction = G::RobotAction;
    type Objective = G::Objective;
    type Reward = R;
    fn initial_state(&self) -> G::State {
        self.0.initial_state()
    }
    fn objectives(&self) -> Vec<G::Objective> {
        self.0.objectives()
    }
    fn prior(&self) -> Vec<f64> {
        self.0.prior()
    }
    fn human_actions(&self, s: &G::State) -> Vec<G::HumanAction> {
        self.0.human_actions(s)
    }
    fn robot_actions(&self, s: &G::State) -> Vec<G::RobotAction> {
        self.0.robot_actions(s)
    }
    fn transition(&self, s: &G::State, h: &G::HumanAction, r: &G::RobotAction) -> Vec<(G::State, f64)> {
        self.0.transition(s, h, r)
    }
    fn reward(&self, s: &G::State, h: &G::HumanAction, r: &G::RobotAction, th: &G::Objective) -> R {
        (self.1)(self.0.reward(s, h, r, th))
    }
    fn is_terminal(&self, s: &G::State) -> bool {
        self.0.is_terminal(s)
    }
    fn discount(&self) -> f64 {
        self.0.discount()
    }
    fn horizon(&self) -> Option<usize> {
        self.0.horizon()
    }
}

fn value<G: CirlGame>(game: &G) -> Vec<u64> {
    let sol = ExactSolver::new(pedagogic(5.0)).solve(&CompiledGame::new(game).unwrap(), Run::default()).unwrap();
    sol.values().iter().map(|v| v.to_bits()).collect()
}

#[test]
fn integer_points_give_the_f64_games_values_bit_for_bit() {
    // Table 1's rewards are whole numbers (1 for a finished recipe, −100 for a ruined
    // kitchen), so points as i32 or i64 convert to the same f64 values exactly.
    let world = CountChefWorld::table1();
    let points = Mapped(world.clone(), |r: f64| r as i32);
    let wide = Mapped(world.clone(), |r: f64| r as i64);
    let want = value(&world);
    assert_eq!(value(&points), want);
    assert_eq!(value(&wide), want);
    let a = CompiledGame::new(&points).unwrap();
    let b = CompiledGame::new(&world).unwrap();
    assert_eq!(a.tables().fingerprint(), b.tables().fingerprint());
}

#[test]
fn f32_rewards_are_the_f64_game_of_their_widened_values() {
    // The toy game's rewards (0.3, 0.5 − 0.1·a_H, …) are not f32 numbers: the f32 game is
    // the f64 game whose rewards are the f32 values widened, exactly.
    let toy = Toy::default();
    let narrow = Mapped(toy.clone(), |r: f64| r as f32);
    let widened = Mapped(toy.clone(), |r: f64| f64::from(r as f32));
    assert_eq!(value(&narrow), value(&widened));
    assert_ne!(value(&narrow), value(&toy), "0.3 is not an f32: the values differ in their last bits");
    let close =
        value(&narrow).iter().zip(value(&toy)).all(|(a, b)| (f64::from_bits(*a) - f64::from_bits(b)).abs() < 1e-6);
    assert!(close);
}

/// A number type whose values have no `f64` form.
#[derive(Debug, Clone, Copy)]
struct Opaque;

impl ToPrimitive for Opaque {
    fn to_i64(&self) -> Option<i64> {
        None
    }
    fn to_u64(&self) -> Option<u64> {
        None
    }
}

#[test]
fn a_reward_that_does_not_convert_is_a_typed_error() {
    let game = Mapped(Toy::default(), |_| Opaque);
    let e = CompiledGame::new(&game).unwrap_err();
    match &e {
        Error::RewardNotConvertible { state, value, .. } => {
            assert_eq!((state.as_str(), value.as_str()), ("0", "Opaque"));
        }
        other => panic!("{other:?}"),
    }
    assert!(e.to_string().contains("does not convert"), "{e}");
    // A NaN of the game's own type is the non-finite error, as for f64.
    let nan = Mapped(Toy::default(), |_| f32::NAN);
    assert!(matches!(CompiledGame::new(&nan), Err(Error::NonFiniteReward { .. })));
}
