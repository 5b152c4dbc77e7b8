//! The suite's games of Shah et al. against the values their own code's definitions give:
//! `scripts/shah-compare/results-7b59ba1.jsonl` is one run of that script, whose
//! `tree_on_their_pomdp` rows search the finite-horizon belief tree of the code's own
//! reduced POMDP (and whose `exact` and `pbvi` rows are their solvers'). Every built-in
//! solved for its own human gives the same value, to the 1e-10 the script prints; their
//! solvers never beat it.

use cirl::prelude::*;
use cirl::spec::BuiltIn;
use serde_json::Value;

/// The built-in of a row's game and parameters, as the script names them.
fn built_in(row: &Value) -> BuiltIn {
    let mut spec = match row["game"].as_str().unwrap() {
        "redblue" => BuiltIn::named("redblue"),
        "worms" => BuiltIn::named("wormy-apples"),
        "mealchoice" => BuiltIn::named("meal-choice"),
        "wardrobe" => BuiltIn::named("wardrobe"),
        other => panic!("a game the suite does not have: {other}"),
    }
    .unwrap();
    for (key, value) in row["params"].as_object().unwrap() {
        spec.set_text(key, &value.to_string()).unwrap();
    }
    spec
}

#[test]
fn every_game_has_the_value_of_the_codes_own_definition() {
    let text =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../scripts/shah-compare/results-7b59ba1.jsonl"))
            .unwrap();
    let rows: Vec<Value> = text.lines().map(|l| serde_json::from_str(l).unwrap()).collect();
    let mut checked = 0;
    for row in rows.iter().filter(|r| r["solver"] == "tree_on_their_pomdp") {
        let (game, human) = built_in(row).compile_with_human().unwrap();
        let sol = ExactSolver::new(HumanModel::given(human.unwrap())).solve(&game, Run::default()).unwrap();
        let theirs = row["value"].as_f64().unwrap();
        assert!((sol.expected_value() - theirs).abs() < 1e-9, "{row}: cirl {}", sol.expected_value());
        // Their solvers, where they finished, reach it at best (PBVI's values are lower
        // bounds of its policies'; exact VI's slack is 1e-3).
        for other in rows.iter().filter(|o| o["game"] == row["game"] && o["params"] == row["params"]) {
            if let (Some(v), "exact" | "pbvi") = (other["value"].as_f64(), other["solver"].as_str().unwrap()) {
                assert!(v <= sol.expected_value() + 1e-9, "{other}");
            }
        }
        checked += 1;
    }
    // RedBlue, both Wormy Apples, seven feedback times of Meal Choice (the default among
    // them) and Wardrobe.
    assert!(checked >= 10, "{checked} rows");
}
