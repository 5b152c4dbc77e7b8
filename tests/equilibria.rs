//! Equilibrium enumeration (paper §4) on the button game and Table 1.

use cirl::domains::{Buttons, Colour};
use cirl::pedagogic::{Enumeration, Selection, Signalling, Start};
use cirl::prelude::*;

fn pedagogic(beta: f64) -> HumanModel {
    HumanModel::pedagogic(Boltzmann::new(beta).unwrap())
}

/// P(modal press) of a separating Boltzmann convention in the button game: the modal press
/// leads the robot to the right object (Q = 1) and the other to the wrong one (Q = 0).
fn modal(beta: f64) -> f64 {
    1.0 / (1.0 + (-beta).exp())
}

/// The binary entropy in bits.
fn h2(p: f64) -> f64 {
    -(p * p.log2() + (1.0 - p) * (1.0 - p).log2())
}

#[test]
fn the_button_game_has_two_conventions_and_babbling() {
    let game = CompiledGame::new(&Buttons::new(0.0).unwrap()).unwrap();
    for beta in [2.0, 5.0] {
        let root = ExactSolver::new(pedagogic(beta)).root_equilibria(&game, &Enumeration::default()).unwrap();
        assert_eq!(root.len(), 1); // the robot only waits at the root
        let found = &root[0];
        assert!(found.nonconverged.is_empty());
        let kinds: Vec<_> = found.equilibria.iter().map(|e| e.signalling).collect();
        assert_eq!(kinds, [Signalling::Pooling, Signalling::Separating, Signalling::Separating], "β = {beta}");
        // Babbling: the uniform policy, the robot learns nothing and fetches blue (the
        // first action) at b = (1/2, 1/2).
        let babble = &found.equilibria[0];
        assert_eq!(babble.starts[0], Start::Literal);
        assert!((babble.expected - 0.5).abs() < 1e-12 && babble.information.abs() < 1e-12);
        assert_eq!(babble.value.as_slice(), &[1.0, 0.0]);
        // The conventions: worth P(modal press), informative by 1 − h(p) bits, mirror images.
        let p = modal(beta);
        let (a, b) = (&found.equilibria[1], &found.equilibria[2]);
        for e in [a, b] {
            assert!((e.expected - p).abs() < 1e-12, "β = {beta}: {}", e.expected);
            assert!((e.information - (1.0 - h2(p))).abs() < 1e-9, "β = {beta}: {}", e.information);
            assert!((e.entropy - 1.0).abs() < 1e-15);
        }
        assert!((a.policy[(0, 0)] - (1.0 - p)).abs() < 1e-9, "the first is the crossed convention");
        assert!((b.policy[(0, 0)] - p).abs() < 1e-9);
        // Every start is accounted for: literal, uniform (the literal policy is uniform, so
        // it is not run twice), the four conventions and 16 random starts.
        let reached: usize = found.equilibria.iter().map(|e| e.starts.len()).sum();
        assert_eq!((found.runs, reached), (1 + 4 + 16, 21));
    }
}

#[test]
fn salience_makes_the_focal_convention_the_selected_one() {
    let beta = 5.0;
    let p = modal(beta);
    let select = |salience: f64, selection: Selection| {
        let game = CompiledGame::new(&Buttons::new(salience).unwrap()).unwrap();
        let sol =
            ExactSolver::new(pedagogic(beta)).with_selection(selection).unwrap().solve(&game, Run::default()).unwrap();
        let root = sol.node(sol.root().unwrap()).unwrap().clone();
        let ep = most_likely_episode(&game, &sol, &Colour::Red).unwrap();
        (sol.expected_value(), root.human_policy[(0, 0)], ep.steps[0].human_action)
    };
    // No salience: payoff-dominant stays babbling (its two starts are one, uniform); the
    // enumerated selection takes the first convention found, the crossed one.
    let (v, blue, _) = select(0.0, Selection::PayoffDominant);
    assert!((v - 0.5).abs() < 1e-12 && (blue - 0.5).abs() < 1e-12);
    let (v, blue, red_press) = select(0.0, Selection::Enumerated);
    assert!((v - p).abs() < 1e-12 && (blue - (1.0 - p)).abs() < 1e-9);
    assert_eq!(red_press, cirl::domains::ButtonAction::Press(Colour::Blue));
    // A 0.01 bonus for pressing her colour: the focal convention is selected, and is worth
    // the bonus more (values from the method, examples/equilibria).
    let (v, blue, red_press) = select(0.01, Selection::Enumerated);
    assert!((v - 1.0036).abs() < 1e-4 && blue > 0.99, "{v} {blue}");
    assert_eq!(red_press, cirl::domains::ButtonAction::Press(Colour::Red));
    let game = CompiledGame::new(&Buttons::new(0.01).unwrap()).unwrap();
    let root = ExactSolver::new(pedagogic(beta)).root_equilibria(&game, &Enumeration::default()).unwrap();
    let found = &root[0];
    assert_eq!(found.equilibria.len(), 2, "the bonus removes the babbling equilibrium");
    assert!(found.equilibria.iter().all(|e| e.signalling == Signalling::Separating));
    let best = found.payoff_dominant().unwrap();
    assert!((best.expected - v).abs() < 1e-12);
}

#[test]
fn the_papers_cirl_row_is_also_the_best_enumerated_equilibrium() {
    // Table 1's payoff-dominant row (literal and uniform starts) is unchanged when every
    // node also tries every convention and 16 random starts (values from the method).
    let game = CompiledGame::new(&CountChefWorld::table1()).unwrap();
    for (beta, paper) in [(1.0, 0.2916), (2.5, 0.7026), (5.0, 0.9727)] {
        let pd = ExactSolver::new(pedagogic(beta)).solve(&game, Run::default()).unwrap();
        let en = ExactSolver::new(pedagogic(beta))
            .with_selection(Selection::Enumerated)
            .unwrap()
            .solve(&game, Run::default())
            .unwrap();
        assert!((en.expected_value() - paper).abs() < 1e-4);
        assert!((en.expected_value() - pd.expected_value()).abs() < 1e-12, "β = {beta}");
        assert!(en.stats().fixed_point_runs > 10 * pd.stats().fixed_point_runs);
        // At the root, the robot's waiting action has several equilibria; the best is the row's.
        let root = ExactSolver::new(pedagogic(beta)).root_equilibria(&game, &Enumeration::default()).unwrap();
        let wait = root.last().unwrap();
        assert!(wait.equilibria.len() >= 5, "β = {beta}: {}", wait.equilibria.len());
        assert!((wait.payoff_dominant().unwrap().expected - paper).abs() < 1e-4);
        // Each equilibrium's information is within [0, H(b)] and its label agrees.
        for e in &wait.equilibria {
            assert!(e.information >= 0.0 && e.information <= e.entropy + 1e-12);
            assert_eq!(e.signalling == Signalling::Pooling, e.information <= 1e-6 * e.entropy);
        }
    }
}

#[test]
fn enumeration_is_deterministic_and_seeded() {
    let game = CompiledGame::new(&CountChefWorld::table1()).unwrap();
    let solver = ExactSolver::new(pedagogic(2.5));
    let e = Enumeration::default().with_seed(11);
    let a = solver.root_equilibria(&game, &e).unwrap();
    assert_eq!(a, solver.root_equilibria(&game, &e).unwrap());
    // Another seed reaches the same equilibria (within the merge tolerance) here.
    let b = solver.root_equilibria(&game, &e.with_seed(12)).unwrap();
    for (x, y) in a.iter().zip(&b) {
        for ex in &x.equilibria {
            assert!(y.equilibria.iter().any(|ey| (ey.expected - ex.expected).abs() < 1e-9));
        }
    }
}

#[test]
fn bad_enumeration_input_is_a_typed_error() {
    let game = CompiledGame::new(&Buttons::new(0.0).unwrap()).unwrap();
    let e = Enumeration::default();
    let solver = ExactSolver::new(pedagogic(5.0));
    let s0 = game.tables().initial_state();
    // The literal human has no fixed point.
    let lit = ExactSolver::new(HumanModel::literal(Rational));
    assert!(matches!(lit.root_equilibria(&game, &e), Err(Error::Unsupported { .. })));
    // Beliefs, states and turns are checked.
    let one = Belief::new(vec![1.0]).unwrap();
    assert!(matches!(solver.equilibria_at(&game, 0, s0, &one, &e), Err(Error::LengthMismatch { .. })));
    // A belief that is not a distribution cannot be made at all.
    assert!(Belief::new(vec![0.7, 0.7]).is_err() && Belief::new(vec![f64::NAN, 0.5]).is_err());
    let half = Belief::uniform(2).unwrap();
    assert!(matches!(solver.equilibria_at(&game, 0, StateId::new(9), &half, &e), Err(Error::IdOutOfRange { .. })));
    assert!(solver.equilibria_at(&game, 2, s0, &half, &e).is_err()); // the horizon
    let done = game.state_id(&cirl::domains::ButtonPhase::Done).unwrap();
    assert!(solver.equilibria_at(&game, 1, done, &half, &e).is_err()); // terminal
    // Enumeration settings.
    assert!(matches!(e.with_random_starts(usize::MAX), Err(Error::InvalidParameter { .. })));
    assert!(matches!(e.with_max_conventions(1 << 21), Err(Error::InvalidParameter { .. })));
    for t in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        assert!(matches!(e.with_tolerance(t), Err(Error::InvalidParameter { name: "tolerance", .. })));
    }
    assert!(matches!(Buttons::new(f64::INFINITY), Err(Error::InvalidParameter { name: "salience", .. })));
    // Many conventions (|A_H|^|Θ| past the cap) are skipped, not allocated.
    assert_eq!(e.conventions(usize::MAX, 3), 0);
    assert_eq!(e.conventions(3, usize::MAX), 0);
}
