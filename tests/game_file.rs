//! The game file's versions: `cirl-game/2` orders its `reward_table` as every table of the
//! crate does, `[a_H][a_R][θ]`; a `cirl-game/1` file (`[a_R][a_H][θ]`) still reads to the
//! same game; and a table in the wrong order is an error that names its axes. (The shipped
//! `games/*.json`, outside this crate's package, are checked both ways in `cli/tests/cli.rs`.)

use cirl::game::{CompiledGame, Label, TabularGame};
use cirl::spec::file::{self, FORMAT};
use serde_json::{Value, json};

/// The tabular form of a compiled file game, which two games share exactly when every
/// state, action, objective, transition, reward, the prior, γ and the horizon agree.
fn tabular(game: &CompiledGame<TabularGame>) -> TabularGame {
    TabularGame::from_compiled(game, |l: Label<'_, TabularGame>| match l {
        Label::State(_, s) | Label::Human(_, _, s) | Label::Robot(_, _, s) | Label::Objective(_, s) => s.clone(),
    })
    .unwrap()
}

fn parse(v: &Value) -> Result<CompiledGame<TabularGame>, file::FileError> {
    file::parse("test.json", &serde_json::to_string_pretty(v).unwrap()).map(|f| f.game)
}

fn same(a: &CompiledGame<TabularGame>, b: &CompiledGame<TabularGame>) {
    assert_eq!(tabular(a), tabular(b));
    assert_eq!(a.tables().fingerprint(), b.tables().fingerprint());
}

/// A one-turn game whose state has three human actions and two robot actions, every
/// reward distinct: `r(h, r; θ) = 100h + 10r + θ`, given by `rewards` entries.
fn uneven(format: Option<&str>) -> Value {
    let mut rewards = Vec::new();
    for (h, ha) in ["x", "y", "z"].iter().enumerate() {
        for (r, ra) in ["p", "q"].iter().enumerate() {
            for (o, ob) in ["a", "b"].iter().enumerate() {
                let reward = (100 * h + 10 * r + o) as f64;
                rewards.push(json!({"human": ha, "robot": ra, "objective": ob, "reward": reward}));
            }
        }
    }
    let mut v = json!({
        "objectives": ["a", "b"],
        "prior": [0.25, 0.75],
        "horizon": 1,
        "states": [
            {"name": "pick", "human_actions": ["x", "y", "z"], "robot_actions": ["p", "q"], "next": "done",
             "rewards": rewards},
            {"name": "done", "terminal": true}
        ]
    });
    if let Some(f) = format {
        v["format"] = json!(f);
    }
    v
}

/// `uneven` with its rewards as a dense `reward_table`, human action first or robot first.
fn dense(format: Option<&str>, human_first: bool) -> Value {
    let mut v = uneven(format);
    let cell = |h: usize, r: usize| json!([(100 * h + 10 * r) as f64, (100 * h + 10 * r + 1) as f64]);
    let table: Vec<Value> = if human_first {
        (0..3).map(|h| json!((0..2).map(|r| cell(h, r)).collect::<Vec<_>>())).collect()
    } else {
        (0..2).map(|r| json!((0..3).map(|h| cell(h, r)).collect::<Vec<_>>())).collect()
    };
    let state = v["states"][0].as_object_mut().unwrap();
    state.remove("rewards");
    state.insert("reward_table".into(), json!(table));
    v
}

#[test]
fn a_version_2_table_is_human_action_first_and_a_version_1_table_reads_the_same() {
    let entries = parse(&uneven(Some(FORMAT))).unwrap();
    // What 0.2 wrote and read: `cirl-game/1`, robot action first, with or without the
    // format field. 0.2 refused a `cirl-game/2` file.
    same(&parse(&dense(Some("cirl-game/1"), false)).unwrap(), &entries);
    same(&parse(&dense(None, false)).unwrap(), &entries);
    same(&parse(&dense(Some("cirl-game/2"), true)).unwrap(), &entries);
    same(&parse(&uneven(Some("cirl-game/1"))).unwrap(), &entries);
    // And the rewards are where the entries put them: r(z, p; b) = 201.
    let t = tabular(&entries);
    let pick = &t.states()[0];
    assert_eq!((pick.human_actions[2].as_str(), pick.robot_actions[0].as_str()), ("z", "p"));
    assert_eq!(pick.rewards[2][0][1], 201.0);
}

#[test]
fn a_table_in_the_other_order_names_its_axes() {
    // Robot action first in a version 2 file: 0.2's order, in the new version.
    let e = parse(&dense(Some(FORMAT), false)).unwrap_err();
    assert_eq!(e.path, "$.states[0].reward_table");
    assert_eq!(
        e.message,
        "reward_table axis 0 (human actions) has length 2, expected 3: a cirl-game/2 reward_table is \
         [human action][robot action][objective]; 2 is the number of robot actions: are the action axes swapped?"
    );
    // Human action first in a version 1 file.
    let e = parse(&dense(Some("cirl-game/1"), true)).unwrap_err();
    assert_eq!(
        e.message,
        "reward_table axis 0 (robot actions) has length 3, expected 2: a cirl-game/1 reward_table is \
         [robot action][human action][objective] (cirl-game/2 puts the human action first); 3 is the number of \
         human actions: are the action axes swapped?"
    );
    // Human action first in a file that names no format: the message says why.
    let e = parse(&dense(None, true)).unwrap_err();
    assert!(e.message.contains("the file names no format, so it is read as cirl-game/1"), "{e}");
    assert!(e.message.contains("\"format\": \"cirl-game/2\" makes it [human action][robot action]"), "{e}");
    // A ragged row names its axis and its place.
    let mut v = dense(Some(FORMAT), true);
    v["states"][0]["reward_table"][1].as_array_mut().unwrap().pop();
    let e = parse(&v).unwrap_err();
    assert_eq!(e.path, "$.states[0].reward_table[1]");
    assert!(e.message.starts_with("reward_table axis 1 (robot actions) has length 1, expected 2: "), "{e}");
    let mut v = dense(Some(FORMAT), true);
    v["states"][0]["reward_table"][2][1] = json!([1.0]);
    let e = parse(&v).unwrap_err();
    assert_eq!(e.path, "$.states[0].reward_table[2][1]");
    assert!(e.message.starts_with("reward_table axis 2 (objectives) has length 1, expected 2: "), "{e}");
}

#[test]
fn an_unknown_version_is_refused_by_name() {
    let e = parse(&uneven(Some("cirl-game/3"))).unwrap_err();
    assert_eq!(e.path, "$.format");
    assert_eq!(
        e.message,
        "unknown format \"cirl-game/3\": expected \"cirl-game/2\" (or \"cirl-game/1\", which this crate also reads)"
    );
}

#[test]
fn a_written_file_is_version_2_human_action_first() {
    let game = parse(&uneven(None)).unwrap();
    let written = file::to_file(&tabular(&game));
    assert_eq!(written.format.as_deref(), Some(FORMAT));
    let text = serde_json::to_string(&written).unwrap();
    assert!(text.starts_with("{\"format\":\"cirl-game/2\""), "{text}");
    // Pair by pair, human action first, and each entry names the human action first.
    let pairs: Vec<(String, String)> =
        written.states[0].transitions.iter().map(|e| (e.human.clone().unwrap(), e.robot.clone().unwrap())).collect();
    let expected: Vec<(String, String)> =
        ["x", "y", "z"].iter().flat_map(|h| ["p", "q"].iter().map(move |r| (h.to_string(), r.to_string()))).collect();
    assert_eq!(pairs, expected);
    assert!(text.contains("{\"human\":\"x\",\"robot\":\"p\",\"next\":\"done\"}"), "{text}");
    same(&file::parse("again", &text).unwrap().game, &game);
}
