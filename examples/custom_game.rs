//! A new game written from scratch against the traits: the paper's §4 example. The human
//! presses a blue or a red button; the robot then fetches the blue or the red object.
//! Run: `cargo run --release --example custom_game`

use cirl::prelude::*;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
enum Phase {
    Press,
    Fetch,
    Done,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)] // Θ
enum Colour {
    Blue,
    Red,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum HumanAct {
    Press(Colour),
    Wait,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum RobotAct {
    Wait,
    Fetch(Colour),
}

/// Turn 1: the robot waits, the human presses a button. Turn 2: the robot fetches an
/// object, the human waits. Reward 1 if the object is the one she wants, plus `salience`
/// for pressing the button of her colour (a focal point, paper §4).
struct Buttons {
    salience: f64,
}

impl CirlGame for Buttons {
    type State = Phase;
    type HumanAction = HumanAct;
    type RobotAction = RobotAct;
    type Objective = Colour;
    type Reward = f64;

    fn initial_state(&self) -> Phase {
        Phase::Press
    }
    fn objectives(&self) -> Vec<Colour> {
        vec![Colour::Blue, Colour::Red]
    }
    fn prior(&self) -> Vec<f64> {
        vec![0.5, 0.5]
    }
    fn human_actions(&self, s: &Phase) -> Vec<HumanAct> {
        match s {
            Phase::Press => vec![HumanAct::Press(Colour::Blue), HumanAct::Press(Colour::Red)],
            _ => vec![HumanAct::Wait],
        }
    }
    fn robot_actions(&self, s: &Phase) -> Vec<RobotAct> {
        match s {
            Phase::Fetch => vec![RobotAct::Fetch(Colour::Blue), RobotAct::Fetch(Colour::Red)],
            _ => vec![RobotAct::Wait],
        }
    }
    fn transition(&self, s: &Phase, _: &HumanAct, _: &RobotAct) -> Vec<(Phase, f64)> {
        vec![(if *s == Phase::Press { Phase::Fetch } else { Phase::Done }, 1.0)]
    }
    fn reward(&self, _: &Phase, h: &HumanAct, r: &RobotAct, theta: &Colour) -> f64 {
        f64::from(*r == RobotAct::Fetch(*theta)) + self.salience * f64::from(*h == HumanAct::Press(*theta))
    }
    fn is_terminal(&self, s: &Phase) -> bool {
        *s == Phase::Done
    }
    fn discount(&self) -> f64 {
        1.0
    }
    fn horizon(&self) -> Option<usize> {
        Some(2)
    }
}

fn main() -> Result<()> {
    let beta = Boltzmann::new(3.0)?;
    for salience in [0.0, 0.01] {
        let game = CompiledGame::new(&Buttons { salience })?;
        for selection in [Selection::PayoffDominant, Selection::UniformStart] {
            let sol = ExactSolver::new(HumanModel::pedagogic(beta))
                .with_selection(selection)?
                .solve(&game, Run::default())?;
            let root = sol.node(sol.root().ok_or(Error::EmptySet { what: "root", context: None })?)?;
            // Row: the press (0 = blue); column: the colour she wants (0 = blue).
            let (b, r) = (root.human_policy[(0, 0)], root.human_policy[(0, 1)]);
            println!(
                "salience {salience}, {selection:?}: value {:.4}; P(press blue | wants blue) {b:.4}, P(press blue | wants red) {r:.4}",
                sol.expected_value()
            );
        }
    }
    println!(
        "Without salience both starts give the babbling fixed point; a small focal point\nmakes either start reach the blue-blue/red-red convention (value includes the bonus)."
    );
    // The episode in the game's own types: she wants red.
    let game = CompiledGame::new(&Buttons { salience: 0.01 })?;
    let sol = ExactSolver::new(HumanModel::pedagogic(beta)).solve(&game, Run::default())?;
    println!("\nMost likely episode when she wants red:\n{}", most_likely_episode(&game, &sol, &Colour::Red)?);
    Ok(())
}
