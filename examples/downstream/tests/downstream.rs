//! What a user's crate does with `cirl`, importing only `cirl` (and serde_json to store
//! JSON): implement a domain, solve it pedagogic and literal, print a typed episode,
//! property-test a belief update with `cirl::testing`, and round-trip a solution through
//! JSON.

use cirl::belief::Belief;
use cirl::prelude::*;
use cirl::proptest::prelude::*;
use cirl::solver::TreeSolution;
use cirl_downstream::{CoffeeBar, Drink, Gesture, Serve, cautious_update, solve_both};

fn game() -> CompiledGame<CoffeeBar> {
    CompiledGame::new(&CoffeeBar { salience: 0.01 }).unwrap()
}

#[test]
fn the_domain_solves_and_the_pedagogic_human_teaches() {
    let g = game();
    let (cirl, irl) = solve_both(&g, 5.0).unwrap();
    // The literal human points only for the bonus (the robot "already knows"), so her
    // gestures say little, and the literal robot mostly serves by the prior.
    assert!(irl.expected_value() < 0.6, "{}", irl.expected_value());
    // The pedagogic human points to teach, and the pragmatic robot reads her.
    assert!(cirl.expected_value() > 0.9, "{}", cirl.expected_value());
    assert!(cirl.termination().is_converged());
}

#[test]
fn a_typed_episode_prints_in_the_users_types() {
    let g = game();
    let (cirl, _) = solve_both(&g, 5.0).unwrap();
    let ep = most_likely_episode(&g, &cirl, &Drink::Latte).unwrap();
    assert_eq!(ep.steps.len(), 2);
    assert_eq!(ep.steps[1].robot_action, Serve::Make(Drink::Latte));
    assert_eq!(ep.steps[0].human_action, Gesture::Milk, "she points at the milk");
    let text = ep.to_string();
    assert!(text.contains("Latte") && text.contains("Make(Latte)"), "{text}");
    println!("{text}");
}

#[test]
fn the_cautious_update_breaks_bayes_and_the_checker_says_so() {
    // The crate's own update obeys the laws of eq. 2 …
    cirl::testing::check_belief_laws(|b: &Belief, l: &[f64]| b.update(l), 256).unwrap();
    // … and the user's clipped one does not.
    let v = cirl::testing::check_belief_laws(|b: &Belief, l: &[f64]| cautious_update(b, l, 0.01), 256).unwrap_err();
    assert_eq!(v.law, "Bayes", "{v}");
}

proptest! {
    /// The cautious update is still a distribution that keeps the prior's zeros.
    #[test]
    fn the_cautious_update_keeps_zero_priors_at_zero(
        (b, l) in (1usize..=5).prop_flat_map(|k| (cirl::testing::belief(k), cirl::testing::likelihood(k)))
    ) {
        let post = cautious_update(&b, &l, 0.01).unwrap();
        prop_assert!((post.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        for (p, q) in b.iter().zip(post.iter()) {
            prop_assert!(p > 0.0 || q == 0.0);
        }
    }
}

#[test]
fn a_solution_round_trips_through_json() {
    let g = game();
    let (cirl, _) = solve_both(&g, 2.5).unwrap();
    let text = serde_json::to_string(&cirl).unwrap();
    let back: TreeSolution = serde_json::from_str(&text).unwrap();
    assert_eq!(back, cirl);
    let t = g.tables();
    assert_eq!(
        back.decide(0, t.initial_state(), t.prior()).unwrap(),
        cirl.decide(0, t.initial_state(), t.prior()).unwrap()
    );
    // The typed episode round-trips too, in the user's own types.
    let ep = most_likely_episode(&g, &back, &Drink::Tea).unwrap();
    let json = serde_json::to_string(&ep).unwrap();
    let ep2: Episode<CoffeeBar> = serde_json::from_str(&json).unwrap();
    assert_eq!(ep2, ep);
    // A corrupted file is an error, not a panic.
    let broken = text.replacen("\"robot_action\":0", "\"robot_action\":7", 1);
    assert!(serde_json::from_str::<TreeSolution>(&broken).is_err());
}
