//! The `cirl` tool end to end: the shipped game files, every subcommand, bad input and
//! exit codes, resumed sweeps, and the figures.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use cirl::domains::{Buttons, ChefWorld, CountChefWorld};
use cirl::prelude::*;

fn cirl(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_cirl"))
        .args(args)
        .current_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/.."))
        .output()
        .expect("the cirl binary runs")
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// A fresh scratch file path for this test.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("cirl-cli-tests-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    let _ = std::fs::remove_file(&p);
    p
}

fn game_file(name: &str) -> String {
    format!("{}/../games/{name}", env!("CARGO_MANIFEST_DIR"))
}

/// The values of a human model on two compiled games, which must agree.
fn same_values<G: CirlGame, H: CirlGame>(a: &CompiledGame<G>, b: &CompiledGame<H>, human: HumanModel) {
    same_solves(a, b, ExactSolver::new(human));
}

fn same_solves<G: CirlGame, H: CirlGame>(a: &CompiledGame<G>, b: &CompiledGame<H>, solver: ExactSolver) {
    let va = solver.solve(a, Run::default()).unwrap();
    let vb = solver.solve(b, Run::default()).unwrap();
    assert_eq!(va.values().len(), vb.values().len());
    for (x, y) in va.values().iter().zip(vb.values().iter()) {
        assert!((x - y).abs() < 1e-12, "{x} vs {y}");
    }
}

/// The game files of Shah et al.'s assistance games are their built-ins (`cirl export NAME
/// --json`), and their `human_policy` sections are the built-ins' own humans, the humans of
/// the code: the exact values for her are the built-in's to the bit, and the literal human
/// at β = 5 gets the same values.
#[test]
fn the_assistance_game_files_carry_the_built_ins_and_their_humans() {
    let beta = Boltzmann::new(5.0).unwrap();
    for name in ["redblue", "wormy-apples", "meal-choice", "wardrobe"] {
        let file = cirl::spec::file::read(&game_file(&format!("{name}.json"))).unwrap();
        let (built, own) = cirl::spec::BuiltIn::named(name).unwrap().compile_with_human().unwrap();
        assert_eq!(file.game.tables().fingerprint(), built.tables().fingerprint(), "{name}");
        let solve = |game: &CompiledGame<cirl::game::TabularGame>, human| {
            let v = ExactSolver::new(HumanModel::given(human)).solve(game, Run::default()).unwrap();
            v.values().iter().map(|x| x.to_bits()).collect::<Vec<_>>()
        };
        assert_eq!(solve(&file.game, file.human.unwrap()), solve(&built, own.unwrap()), "{name}");
        same_values(&file.game, &built, HumanModel::literal(beta));
    }
}

#[test]
fn the_shipped_game_files_solve_as_the_built_in_domains() {
    let table1 = cirl::spec::file::load(&game_file("table1.json")).unwrap();
    let built = CompiledGame::new(&CountChefWorld::table1()).unwrap();
    let seed = cirl::spec::file::load(&game_file("seed-chefworld.json")).unwrap();
    let built_seed = CompiledGame::new(&ChefWorld::paper()).unwrap();
    let buttons = cirl::spec::file::load(&game_file("buttons.json")).unwrap();
    let built_buttons = CompiledGame::new(&Buttons::new(0.0).unwrap()).unwrap();
    for beta in [1.0, 5.0] {
        let b = Boltzmann::new(beta).unwrap();
        same_values(&table1, &built, HumanModel::pedagogic(b));
        same_values(&table1, &built, HumanModel::literal(b));
        same_values(&table1, &built, HumanModel::irl_baseline(b, 0.95).unwrap());
        same_values(&seed, &built_seed, HumanModel::pedagogic(b));
        same_values(&seed, &built_seed, HumanModel::literal(b));
        let enumerated = ExactSolver::new(HumanModel::pedagogic(b)).with_selection(Selection::Enumerated).unwrap();
        same_solves(&buttons, &built_buttons, enumerated);
        same_values(&buttons, &built_buttons, HumanModel::pedagogic(b));
    }
    same_values(&table1, &built, HumanModel::pedagogic(Rational));
    let off = cirl::spec::file::load(&game_file("off-switch.json")).unwrap();
    let built_off = CompiledGame::new(&cirl::domains::OffSwitch::default_game()).unwrap();
    for rule in [HumanModel::literal(Rational), HumanModel::literal(Boltzmann::new(5.0).unwrap())] {
        same_values(&off, &built_off, rule);
    }
}

#[test]
fn solve_prints_the_papers_cell() {
    let o = cirl(&["solve", "games/table1.json", "--beta", "5"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    assert!(out.lines().any(|l| l.trim_start().starts_with("expected") && l.contains("0.9727")), "{out}");
    // --beta=5 works as well, and --json gives one object.
    let o = cirl(&["solve", "table1", "--beta=5", "--human", "irl", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(stdout(&o).trim()).unwrap();
    assert!((v["expected"].as_f64().unwrap() - 0.4555).abs() < 5e-5, "{v}");
    assert_eq!(v["values"].as_object().unwrap().len(), 4);
    // The other solvers run through the same front end.
    for solver in ["plans", "grid", "pbvi"] {
        let o = cirl(&["solve", "buttons?salience=0.01", "--solver", solver, "--json", "--quiet"]);
        assert!(o.status.success(), "{solver}: {}", stderr(&o));
    }
    let o = cirl(&["solve", "table1", "--solver", "pomcp", "--simulations", "3000", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).contains("std_error"));
    // --memo-belief centre: within 1e-9 of the default rule; --parallel is gone (0.3).
    let game = "chefworld:seed?recipes=soup,salad&horizon=6";
    let first: serde_json::Value =
        serde_json::from_str(stdout(&cirl(&["solve", game, "--json", "-q"])).trim()).unwrap();
    let o = cirl(&["solve", game, "--json", "--quiet", "--memo-belief", "centre"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let centre: serde_json::Value = serde_json::from_str(stdout(&o).trim()).unwrap();
    let (a, b) = (first["expected"].as_f64().unwrap(), centre["expected"].as_f64().unwrap());
    assert!((a - b).abs() < 1e-9 && a > 0.5, "{a} vs {b}");
    let o = cirl(&["solve", game, "--json", "--quiet", "--parallel"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--parallel"), "{}", stderr(&o));
}

#[test]
fn check_prints_the_sizes() {
    let o = cirl(&["check", "games/buttons.json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    for want in
        ["states declared     3", "reachable states    3 (1 terminal)", "objectives          2 (wants blue, wants red)"]
    {
        assert!(out.contains(want), "{want:?} in {out}");
    }
    let o = cirl(&["check", "chefworld:seed?recipes=soup,salad&horizon=3"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).contains("reachable states    18"));
}

#[test]
fn bad_input_exits_2_with_the_file_path_and_line() {
    let bad = scratch("bad.json");
    std::fs::write(
        &bad,
        "{\n  \"objectives\": [\"a\", \"b\"],\n  \"horizon\": 2,\n  \"states\": [\n    {\"name\": \"s\", \"human_actions\": [\"x\"], \"robot_actions\": [\"y\"],\n     \"next\": {\"s\": 0.5, \"t\": 0.6}},\n    {\"name\": \"t\", \"terminal\": true}\n  ]\n}\n",
    )
    .unwrap();
    let o = cirl(&["check", bad.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    let err = stderr(&o);
    assert!(err.contains("bad.json:6:") && err.contains("$.states[0].next") && err.contains("sum to 1.1"), "{err}");
    // A typo in a field name, an unknown state, a syntax error.
    std::fs::write(&bad, "{\"objectives\": [\"a\"], \"horizon\": 1, \"states\": [{\"name\": \"s\", \"nxt\": \"s\"}]}")
        .unwrap();
    let err = stderr(&cirl(&["check", bad.to_str().unwrap()]));
    assert!(err.contains("$.states[0].nxt") && err.contains("unknown field"), "{err}");
    std::fs::write(
        &bad,
        "{\"objectives\": [\"a\"], \"horizon\": 1, \"states\": [{\"name\": \"s\", \"human_actions\": [\"x\"], \"robot_actions\": [\"y\"], \"next\": \"nowhere\"}]}",
    )
    .unwrap();
    let err = stderr(&cirl(&["check", bad.to_str().unwrap()]));
    assert!(err.contains("no state is named \"nowhere\""), "{err}");
    std::fs::write(&bad, "{\"objectives\": [\"a\"],,}").unwrap();
    let o = cirl(&["check", bad.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains(":1:"), "{}", stderr(&o));
    // Bad flags and values.
    let returns = scratch("returns.jsonl");
    std::fs::write(&returns, "{\"return\": 1.0}\n").unwrap();
    let returns_file = returns.to_str().unwrap().to_string();
    for args in [
        vec!["solve", "table1", "--beta", "0"],
        vec!["solve", "table1", "--beta=fast"],
        vec!["solve", "table1", "--solver", "magic"],
        vec!["solve", "table1", "--solver", "grid", "--memo-belief", "centre"],
        vec!["solve", "table1", "--memo-belief", "middle"],
        vec!["solve", "table1", "--human", "stubborn"],
        vec!["solve", "table1", "--human", "literal", "--selection", "uniform"],
        vec!["solve", "table1", "--prior", "0.5,0.6"],
        vec!["solve", "table1?cap=3"],
        vec!["solve", "chefworld:seed?recipes=pizza"],
        vec!["solve", "nowhere.json"],
        vec!["solve", "table1", "--bogus"],
        vec!["simulate", "table1", "--episodes", "0"],
        vec!["simulate", "table1", "--episodes", "18446744073709551615"],
        vec!["export", "table1"],
        vec!["plot", "belief", "table1", "--objective", "pizza", "-o", "/tmp/never.svg"],
        // Counts past a byte are refused, not clamped; a histogram's bins are bounded.
        vec!["solve", "chefworld:counts?recipes=0,256,1;1,0,2&cap=2"],
        vec!["solve", "chefworld:counts?recipes=0,2,1;1,0,2&cap=300"],
        vec!["plot", "histogram", returns_file.as_str(), "--bins", "18446744073709551615", "-o", "/tmp/never.svg"],
    ] {
        let o = cirl(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(!stderr(&o).trim().is_empty());
    }
}

#[test]
fn messages_name_the_tools_flags_not_rust_types() {
    for (args, says) in [
        (&["solve", "table1", "--solver", "coordinator"][..], "use --solver plans"),
        (
            &["solve", "table1", "--solver", "coordinator", "--beta", "rational", "--human", "literal"][..],
            "--solver plans",
        ),
        (&["solve", "table1", "--solver", "pomcp", "--human", "irl"][..], "use --solver tree or plans"),
        (&["solve", "table1", "--beta", "0"][..], "'--beta <BETA>': expected a positive number or `rational`"),
        (&["solve", "table1", "--beta", "1e400"][..], "'--beta <BETA>': expected a positive number or `rational`"),
        (&["solve", "table1", "--solver", "pomcp", "--simulations", "1000000000000000"][..], "lower --simulations"),
        (
            &["solve", "table1", "--solver", "grid", "--resolution", "1000000"][..],
            "the memory budget of docs/limits.md",
        ),
        (
            &["solve", "table1", "--solver", "grid", "--memo-belief", "centre"][..],
            "--memo-belief applies to --solver tree",
        ),
        (
            &["solve", "table1", "--solver", "magic"][..],
            "[possible values: tree, plans, pbvi, grid, pomcp, coordinator]",
        ),
        (&["sweep", "table1", "--humans", "literal,stubborn", "-o", "/tmp/never.csv"][..], "'--humans <HUMANS>'"),
        (&["simulate", "table1", "--human", "irl"][..], "[possible values: literal, pedagogic, uniform]"),
        (&["export", "table1", "--pomdp", "mdp"][..], "[possible values: literal, coordinator]"),
    ] {
        let o = cirl(args);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        let err = stderr(&o);
        assert!(err.contains(says), "{args:?}: {says:?} in {err}");
        for rust in ["PlanSolver", "Solver::", "Limits::", "Rational`", "Boltzmann {", "TeamOptimal", "with_"] {
            assert!(!err.contains(rust), "{args:?}: {rust:?} in {err}");
        }
    }
    // Lists keep their spellings: spaces around the commas are ignored.
    let out = scratch("spaced.csv");
    let o = sweep_into(&out, &["table1", "--humans", "literal, pedagogic", "--betas", "5, rational"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(sweep_rows(&out).len(), 4);
}

#[test]
fn equilibria_lists_the_roots_fixed_points_as_the_library_does() {
    // The paper's §4 button game at β = 5: the babbling equilibrium, then the two
    // separating conventions, with the library's values to the bit.
    let o = cirl(&["equilibria", "buttons", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(stdout(&o).trim()).unwrap();
    let root = v["root"].as_array().unwrap();
    let solver = ExactSolver::new(HumanModel::pedagogic(Boltzmann::new(5.0).unwrap()));
    let game = CompiledGame::new(&Buttons::new(0.0).unwrap()).unwrap();
    let want = solver.root_equilibria(&game, &cirl::pedagogic::Enumeration::default()).unwrap();
    assert_eq!(root.len(), want.len());
    for (row, at) in root.iter().zip(&want) {
        let got = row["equilibria"].as_array().unwrap();
        assert_eq!(got.len(), at.equilibria.len());
        for (g, e) in got.iter().zip(&at.equilibria) {
            assert_eq!(g["expected"].as_f64().unwrap().to_bits(), e.expected.to_bits());
            assert_eq!(g["signalling"], e.signalling.to_string());
            assert_eq!(g["starts"].as_array().unwrap().len(), e.starts.len());
        }
    }
    let kinds: Vec<_> = root[0]["equilibria"].as_array().unwrap().iter().map(|e| e["signalling"].clone()).collect();
    assert_eq!(kinds, ["pooling", "separating", "separating"]);
    // The table names the starts; Table 1's best equilibrium is the paper's CIRL cell.
    let out = stdout(&cirl(&["equilibria", "buttons"]));
    assert!(out.contains("pooling") && out.contains("literal"), "{out}");
    let v: serde_json::Value = serde_json::from_str(stdout(&cirl(&["equilibria", "table1", "--json"])).trim()).unwrap();
    let best = v["root"]
        .as_array()
        .unwrap()
        .iter()
        .flat_map(|r| r["equilibria"].as_array().unwrap().iter().map(|e| e["expected"].as_f64().unwrap()))
        .fold(f64::NEG_INFINITY, f64::max);
    assert!((best - 0.9727).abs() < 5e-5, "{best}");
    // Bad settings exit 2 and name the flag's setting.
    for (flag, value) in [("--tolerance", "0"), ("--random-starts", "100000000"), ("--beta", "0")] {
        let o = cirl(&["equilibria", "table1", flag, value]);
        assert_eq!(o.status.code(), Some(2), "{flag} {value}");
        let name = flag.trim_start_matches("--").replace('-', "_");
        assert!(stderr(&o).contains(&name) || stderr(&o).contains(flag), "{}", stderr(&o));
    }
}

#[test]
fn suite_solves_every_game_with_both_solvers() {
    let out = scratch("suite.json");
    let o = cirl(&["suite", "--simulations", "300", "--json", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).contains("chefworld"), "{}", stdout(&o));
    let rows: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    let rows = rows.as_array().unwrap();
    // Two solvers for the literal and the pedagogic human, and for the game's own human
    // where it has one.
    let own: Vec<&str> = cirl_cli::suite::GAMES
        .into_iter()
        .filter(|g| cirl::spec::BuiltIn::named(g).unwrap().compile_with_human().unwrap().1.is_some())
        .collect();
    assert!(own.contains(&"redblue"), "{own:?}");
    let skipped = cirl_cli::suite::SKIPPED.len();
    assert_eq!(rows.len(), cirl_cli::suite::GAMES.len() * 2 * 2 + own.len() * 2 - skipped);
    for (game, human, solver, _) in cirl_cli::suite::SKIPPED {
        assert!(!rows.iter().any(|r| r["game"] == game && r["human"] == human && r["solver"] == solver));
    }
    let value = |game: &str, human: &str, solver: &str| {
        let r = rows.iter().find(|r| r["game"] == game && r["human"] == human && r["solver"] == solver).unwrap();
        r["value"].as_f64().unwrap()
    };
    for r in rows.iter().filter(|r| r["solver"] == "tree") {
        assert!(r["check"].as_f64().unwrap().abs() < 1e-9, "{r}");
    }
    // The paper's Table 1 cells (CIRL, and the time-indexed literal robot of docs/research.md).
    assert!((value("table1", "pedagogic", "tree") - 0.9727).abs() < 5e-5);
    assert!((value("table1", "literal", "tree") - 0.6955).abs() < 5e-5);
    // Against the literal human the exact literal robot is the best robot: POMCP's
    // deployed robot cannot beat it.
    for game in cirl_cli::suite::GAMES.into_iter().filter(|g| *g != "wardrobe") {
        assert!(value(game, "literal", "pomcp") <= value(game, "literal", "tree") + 1e-9, "{game}");
    }
    for game in own {
        assert!(value(game, "given", "pomcp") <= value(game, "given", "tree") + 1e-9, "{game}");
    }
    assert!(value("wardrobe", "literal", "tree") > 0.0);
    // RedBlue's own human shows her colour at the fork: γ + γ² (by hand).
    assert!((value("redblue", "given", "tree") - 1.71).abs() < 1e-12);
}

#[test]
fn help_describes_every_flag() {
    for (sub, flags) in [
        (
            "solve",
            &["--solver", "--human", "--beta", "--selection", "--gamma-h", "--prior", "--horizon", "--json", "--quiet"]
                [..],
        ),
        ("simulate", &["--robot", "--robot-beta", "--human", "--beta", "--episodes", "--seed", "--format"][..]),
        ("sweep", &["--betas", "--humans", "--solvers", "--priors", "--out", "--format", "--quiet"][..]),
        ("export", &["--pomdp", "--json", "--out"][..]),
        ("suite", &["--simulations", "--seed", "--json", "--svg"][..]),
        (
            "equilibria",
            &["--beta", "--random-starts", "--seed", "--max-conventions", "--tolerance", "--prior", "--json"][..],
        ),
    ] {
        let o = cirl(&[sub, "--help"]);
        assert!(o.status.success());
        let out = stdout(&o);
        for f in flags {
            let lines: Vec<&str> = out.lines().collect();
            let i = lines
                .iter()
                .position(|l| l.trim_start().starts_with(f) || l.contains(&format!(", {f}")))
                .unwrap_or_else(|| panic!("{sub} --help lacks {f}"));
            // The description follows the flag and its value, on its line or the next.
            let rest: Vec<&str> = lines[i].split_whitespace().skip_while(|w| !w.starts_with(f)).skip(1).collect();
            let described =
                rest.iter().any(|w| !w.starts_with('<')) || lines.get(i + 1).is_some_and(|n| n.trim().len() > 3);
            assert!(described, "{sub} {f}: no description in {:?}", lines[i]);
        }
    }
}

#[test]
fn simulate_is_seeded_and_reports_the_mean() {
    let args = ["simulate", "table1", "--robot", "literal", "--human", "pedagogic", "--episodes", "400", "--seed", "3"];
    let a = cirl(&args);
    assert!(a.status.success(), "{}", stderr(&a));
    assert_eq!(stdout(&a), stdout(&cirl(&args)), "same seed, same rows");
    assert_eq!(stdout(&a).lines().count(), 400);
    let err = stderr(&a);
    let mean: f64 = err.split_whitespace().nth(2).unwrap().parse().unwrap();
    let se: f64 = err.split_whitespace().nth(4).unwrap().parse().unwrap();
    // The exact value of this pairing is 0.8520 (examples/misspecification).
    assert!((mean - 0.8520).abs() < 4.0 * se, "{err}");
    let o = cirl(&["simulate", "table1", "--episodes", "5", "--format", "csv"]);
    let out = stdout(&o);
    assert!(out.starts_with("episode,objective,return,probability,turns,robot,robot_beta,human,beta\n"), "{out}");
    assert!(out.lines().nth(1).unwrap().ends_with(",pedagogic,5,pedagogic,5"), "{out}");
    assert_eq!(out.lines().count(), 6);
}

/// A sweep row's fields by name.
type Fields = BTreeMap<String, String>;

/// A sweep file's rows, each a map from its CSV column or JSON key to its text (a JSON
/// row's `values` left out, an empty CSV cell left out).
fn sweep_rows(path: &Path) -> Vec<Fields> {
    let text = std::fs::read_to_string(path).unwrap();
    if text.starts_with('{') {
        text.lines()
            .map(|l| {
                let v: serde_json::Value = serde_json::from_str(l).unwrap();
                v.as_object()
                    .unwrap()
                    .iter()
                    .filter(|(k, _)| *k != "values")
                    .map(|(k, x)| (k.clone(), x.as_str().map_or_else(|| x.to_string(), str::to_string)))
                    .collect()
            })
            .collect()
    } else {
        let mut r = csv::Reader::from_reader(text.as_bytes());
        let head: Vec<String> = r.headers().unwrap().iter().map(str::to_string).collect();
        r.records()
            .map(|rec| {
                let rec = rec.unwrap();
                head.iter().cloned().zip(rec.iter().map(str::to_string)).filter(|(_, v)| !v.is_empty()).collect()
            })
            .collect()
    }
}

/// A row's expected value.
fn expected(row: &Fields) -> f64 {
    row["expected"].parse().unwrap()
}

/// The expected value that `cirl solve ARGS --json` prints.
fn solved(args: &[&str]) -> f64 {
    let mut all = vec!["solve"];
    all.extend_from_slice(args);
    all.extend(["--json", "-q"]);
    let o = cirl(&all);
    assert!(o.status.success(), "{all:?}: {}", stderr(&o));
    serde_json::from_str::<serde_json::Value>(stdout(&o).trim()).unwrap()["expected"].as_f64().unwrap()
}

/// `cirl sweep ARGS --out OUT -q`.
fn sweep_into(out: &Path, args: &[&str]) -> Output {
    let mut all = vec!["sweep"];
    all.extend_from_slice(args);
    all.extend(["--out", out.to_str().unwrap(), "-q"]);
    cirl(&all)
}

/// A sweep of `base` into a fresh file, then a rerun with one setting changed (`changed`):
/// refused with exit 2, a message with `says` (the setting, the file's value and the new
/// one), and the file untouched; then the same rerun with --append adds its rows, with
/// `column` = `value`, after the first ones. Returns the first rows and the added ones.
fn changed_setting(
    name: &str,
    base: &[&str],
    changed: &[&str],
    says: &str,
    column: &str,
    value: &str,
) -> (Vec<Fields>, Vec<Fields>) {
    for ext in ["csv", "jsonl"] {
        let out = scratch(&format!("{name}.{ext}"));
        let fmt = ["--format", ext];
        let o = sweep_into(&out, &[base, &fmt[..]].concat());
        assert!(o.status.success(), "{name}: {}", stderr(&o));
        let before = std::fs::read_to_string(&out).unwrap();
        let first = sweep_rows(&out);
        assert!(!first.is_empty());
        let o = sweep_into(&out, &[changed, &fmt[..]].concat());
        assert_eq!(o.status.code(), Some(2), "{name}: {}", stderr(&o));
        let err = stderr(&o);
        assert!(err.contains(says) && err.contains("--append"), "{name} ({ext}): {says:?} in {err}");
        assert_eq!(std::fs::read_to_string(&out).unwrap(), before, "{name}: a refused rerun leaves the file");
        let o = sweep_into(&out, &[changed, &fmt[..], &["--append"]].concat());
        assert!(o.status.success(), "{name}: {}", stderr(&o));
        let after = std::fs::read_to_string(&out).unwrap();
        assert!(after.starts_with(&before), "{name}: --append keeps the rows");
        let rows = sweep_rows(&out);
        let added = rows[first.len()..].to_vec();
        assert!(!added.is_empty(), "{name}: --append adds rows");
        for r in &added {
            assert_eq!(r.get(column).map(String::as_str), Some(value), "{name}: {r:?}");
        }
        // Both sets are now in the file: each rerun skips all its rows, with --append.
        for args in [base, changed] {
            assert!(sweep_into(&out, &[args, &fmt[..], &["--append"]].concat()).status.success());
        }
        assert_eq!(std::fs::read_to_string(&out).unwrap(), after, "{name}: nothing rewritten");
        if ext == "jsonl" {
            return (first, added);
        }
    }
    unreachable!()
}

/// The single row of `rows` with these column values.
fn row<'a>(rows: &'a [Fields], want: &[(&str, &str)]) -> &'a Fields {
    let found: Vec<_> =
        rows.iter().filter(|r| want.iter().all(|(k, v)| r.get(*k).map(String::as_str) == Some(v))).collect();
    assert_eq!(found.len(), 1, "{want:?} in {rows:?}");
    found[0]
}

#[test]
fn sweeps_resume_and_repair_a_cut_row() {
    let out = scratch("sweep.csv");
    let args = ["games/table1.json", "--betas", "1,5,rational", "--humans", "literal,pedagogic"];
    let o = sweep_into(&out, &args);
    assert!(o.status.success(), "{}", stderr(&o));
    let first = std::fs::read_to_string(&out).unwrap();
    assert_eq!(first.lines().count(), 7, "{first}");
    let rows = sweep_rows(&out);
    let cell = row(&rows, &[("human", "pedagogic"), ("beta", "5")]);
    assert_eq!(expected(cell), solved(&["games/table1.json", "--beta", "5"]));
    assert!((expected(cell) - 0.9727).abs() < 5e-5);
    // Each row records the game and every setting that made it.
    let fp = cell["game"].clone();
    assert_eq!(fp.len(), 16, "{fp}");
    for (k, v) in [
        ("solver", "tree"),
        ("prior", "0.25 0.25 0.25 0.25"),
        ("horizon", "2"),
        ("selection", "payoff"),
        ("memo_belief", "first"),
    ] {
        assert_eq!(cell[k], v, "{k}");
    }
    assert!(!cell.contains_key("gamma_h") && !cell.contains_key("simulations"), "{cell:?}");
    assert!(!row(&rows, &[("human", "literal"), ("beta", "5")]).contains_key("selection"));
    // A rerun with the same settings skips every row.
    let mut again = vec!["sweep"];
    again.extend_from_slice(&args);
    again.extend(["--out", out.to_str().unwrap()]);
    let o = cirl(&again);
    assert!(o.status.success());
    assert!(stderr(&o).contains("0 rows written, 6 already there"), "{}", stderr(&o));
    assert_eq!(std::fs::read_to_string(&out).unwrap(), first);
    // An interrupted run leaves a cut row; the next run removes it and adds the new cells:
    // a wider grid of the same settings needs no --append.
    std::fs::write(&out, format!("{first}{fp},tree,pedagogic,2.5,0.2")).unwrap();
    let wider = ["games/table1.json", "--betas", "1,2.5,5,rational", "--humans", "literal,pedagogic"];
    let o = sweep_into(&out, &wider);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(&out).unwrap();
    assert_eq!(text.lines().count(), 9, "{text}");
    assert!(text.starts_with(&first) && text.ends_with('\n'));
    let rows = sweep_rows(&out);
    let cell = row(&rows, &[("human", "pedagogic"), ("beta", "2.5")]);
    assert_eq!(expected(cell), solved(&["games/table1.json", "--beta", "2.5"]));
    row(&rows, &[("human", "pedagogic"), ("beta", "5")]);
    // Another game's CSV has other columns: refused, even with --append.
    for extra in [&[][..], &["--append"][..]] {
        let o = sweep_into(&out, &[&["buttons"][..], extra].concat());
        assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
        assert!(stderr(&o).contains("its columns are not this sweep's"), "{}", stderr(&o));
    }
    // A file of the other format is refused.
    let o = sweep_into(&out, &["games/table1.json", "--format", "jsonl"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("give --format csv"), "{}", stderr(&o));
    // JSON lines resume too, and take another game's rows with --append.
    let jl = scratch("sweep.jsonl");
    let ja = ["buttons", "--betas", "2,rational", "--format", "jsonl"];
    assert!(sweep_into(&jl, &ja).status.success());
    let before = std::fs::read_to_string(&jl).unwrap();
    assert!(sweep_into(&jl, &ja).status.success());
    assert_eq!(std::fs::read_to_string(&jl).unwrap(), before);
    assert_eq!(before.lines().count(), 4);
    let o = sweep_into(&jl, &["table1", "--betas", "5", "--format", "jsonl"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("the game (its fingerprint) is"), "{}", stderr(&o));
    assert!(sweep_into(&jl, &["table1", "--betas", "5", "--format", "jsonl", "--append"]).status.success());
    let rows = sweep_rows(&jl);
    assert_eq!(rows.len(), 6);
    assert_eq!(expected(row(&rows, &[("human", "pedagogic"), ("beta", "5")])), solved(&["table1"]));
}

#[test]
fn a_rerun_with_every_setting_the_same_skips_every_row() {
    let args = [
        "games/table1.json",
        "--solvers",
        "tree,plans,pbvi,grid,pomcp",
        "--humans",
        "literal,pedagogic",
        "--betas",
        "2.5,rational",
        "--priors",
        "0.25,0.25,0.25,0.25;0.7,0.1,0.1,0.1",
        "--horizon",
        "2",
        "--selection",
        "literal",
        "--gamma-h",
        "0.9",
        "--memo-belief",
        "centre",
        "--resolution",
        "3",
        "--points",
        "12",
        "--simulations",
        "400",
        "--seed",
        "9",
    ];
    for ext in ["csv", "jsonl"] {
        let out = scratch(&format!("same.{ext}"));
        let all = [&args[..], &["--format", ext]].concat();
        let o = sweep_into(&out, &all);
        assert!(o.status.success(), "{}", stderr(&o));
        let before = std::fs::read_to_string(&out).unwrap();
        let rows = sweep_rows(&out);
        assert_eq!(rows.len(), 5 * 2 * 2 * 2);
        let o = cirl(&[&["sweep"][..], &all, &["--out", out.to_str().unwrap()]].concat());
        assert!(o.status.success(), "{}", stderr(&o));
        assert!(stderr(&o).contains("0 rows written, 40 already there"), "{}", stderr(&o));
        assert_eq!(std::fs::read_to_string(&out).unwrap(), before);
        // Each row keeps the settings its solver and human model read, and its numbers are
        // the solve's of those settings.
        let pomcp =
            row(&rows, &[("solver", "pomcp"), ("human", "literal"), ("beta", "2.5"), ("prior", "0.7 0.1 0.1 0.1")]);
        assert_eq!((pomcp["simulations"].as_str(), pomcp["seed"].as_str(), pomcp.get("gamma_h")), ("400", "9", None));
        assert!(!pomcp.contains_key("memo_belief") && !pomcp.contains_key("resolution"), "{pomcp:?}");
        let pbvi = row(
            &rows,
            &[("solver", "pbvi"), ("human", "pedagogic"), ("beta", "rational"), ("prior", "0.25 0.25 0.25 0.25")],
        );
        assert_eq!((pbvi["resolution"].as_str(), pbvi["points"].as_str()), ("3", "12"));
        // The selection is the equilibrium solvers' (tree and grid): point-based plans have none.
        assert!(!pbvi.contains_key("selection"), "{pbvi:?}");
        let tree =
            row(&rows, &[("solver", "tree"), ("human", "pedagogic"), ("beta", "2.5"), ("prior", "0.7 0.1 0.1 0.1")]);
        assert_eq!(tree["memo_belief"], "centre");
        assert_eq!(
            expected(tree),
            solved(&[
                "games/table1.json",
                "--beta",
                "2.5",
                "--prior",
                "0.7,0.1,0.1,0.1",
                "--selection",
                "literal",
                "--memo-belief",
                "centre"
            ])
        );
        assert_eq!(
            expected(pomcp),
            solved(&[
                "games/table1.json",
                "--solver",
                "pomcp",
                "--human",
                "literal",
                "--beta",
                "2.5",
                "--prior",
                "0.7,0.1,0.1,0.1",
                "--simulations",
                "400",
                "--seed",
                "9"
            ])
        );
    }
}

#[test]
fn a_rerun_of_another_game_refuses_then_appends() {
    let text = std::fs::read_to_string(game_file("table1.json")).unwrap();
    // One reward of the game changed: another fingerprint.
    let changed = scratch("table1-reward.json");
    let edited = text.replacen("\"reward\": -100.0", "\"reward\": -99.0", 1);
    assert_ne!(edited, text);
    std::fs::write(&changed, edited).unwrap();
    let base = ["games/table1.json", "--betas", "5"];
    let (first, added) = changed_setting(
        "game",
        &base,
        &[changed.to_str().unwrap(), "--betas", "5"],
        "the game (its fingerprint) is",
        "beta",
        "5",
    );
    let (old, new) = (&first[0]["game"], &added[0]["game"]);
    assert_ne!(old, new);
    assert_eq!(first.len(), added.len());
    for r in &added {
        let human = r["human"].as_str();
        assert_eq!(expected(r), solved(&[changed.to_str().unwrap(), "--human", human]));
    }
    let msg = scratch("game-msg.csv");
    assert!(sweep_into(&msg, &base).status.success());
    let o = sweep_into(&msg, &[changed.to_str().unwrap(), "--betas", "5"]);
    assert!(
        stderr(&o).contains(&format!("the game (its fingerprint) is {old} in the file, {new} in this sweep")),
        "{}",
        stderr(&o)
    );
}

#[test]
fn the_fingerprint_ignores_the_layout_and_sees_names_and_numbers() {
    let text = std::fs::read_to_string(game_file("table1.json")).unwrap();
    let value: serde_json::Value = serde_json::from_str(&text).unwrap();
    let fingerprint = |name: &str, body: &str| {
        let game = scratch(name);
        std::fs::write(&game, body).unwrap();
        let out = scratch(&format!("{name}.csv"));
        let o = sweep_into(&out, &[game.to_str().unwrap(), "--betas", "5", "--humans", "pedagogic"]);
        assert!(o.status.success(), "{name}: {}", stderr(&o));
        let rows = sweep_rows(&out);
        assert_eq!(expected(&rows[0]), solved(&[game.to_str().unwrap()]), "{name}");
        rows[0]["game"].clone()
    };
    let shipped = fingerprint("as-shipped.json", &text);
    // The same game compact, and re-indented by four spaces: the same fingerprint.
    assert_eq!(fingerprint("compact.json", &value.to_string()), shipped);
    let indented = text.lines().map(|l| format!("    {l}\n")).collect::<String>().replace("  ", "    ");
    assert_eq!(fingerprint("indented.json", &indented), shipped);
    // So a rerun on the re-indented file skips every row.
    let out = scratch("indent-rerun.csv");
    assert!(sweep_into(&out, &["games/table1.json", "--betas", "5"]).status.success());
    let before = std::fs::read_to_string(&out).unwrap();
    let again = scratch("indented-again.json");
    std::fs::write(&again, &indented).unwrap();
    let o = sweep_into(&out, &[again.to_str().unwrap(), "--betas", "5"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(std::fs::read_to_string(&out).unwrap(), before);
    // A state's name, an action's name, an objective's name, a reward, a probability.
    let renamed_state = text.replace("\"1,0,0\"", "\"one,0,0\"");
    let renamed_action = text.replace("\"add 2\"", "\"put 2\"");
    let renamed_objective = text.replace("\"2,1,1\"", "\"2;1;1\"");
    let reward = text.replacen("\"reward\": 1.0", "\"reward\": 0.5", 1);
    let discount = text.replacen("\"discount\": 1.0", "\"discount\": 0.9", 1);
    for (name, body) in [
        ("state.json", renamed_state),
        ("action.json", renamed_action),
        ("objective.json", renamed_objective),
        ("reward.json", reward),
        ("discount.json", discount),
    ] {
        assert_ne!(body, text, "{name}");
        assert_ne!(fingerprint(name, &body), shipped, "{name}");
    }
    // The library's value: the same on every platform and run (FNV-1a of the tables).
    let loaded = cirl_cli::spec::load("games/table1.json")
        .unwrap_or_else(|_| cirl_cli::spec::load(&game_file("table1.json")).unwrap());
    assert_eq!(cirl_cli::sweep::hex(cirl_cli::sweep::fingerprint(&loaded.game).unwrap()), shipped);
    let built = cirl_cli::spec::load("table1").unwrap();
    assert_eq!(
        cirl_cli::sweep::hex(cirl_cli::sweep::fingerprint(&built.game).unwrap()),
        shipped,
        "the built-in is the file"
    );
}

#[test]
fn a_rerun_with_another_solver_refuses_then_appends() {
    let base = ["table1", "--betas", "5", "--humans", "pedagogic"];
    let (_, added) = changed_setting(
        "solver",
        &base,
        &["table1", "--betas", "5", "--humans", "pedagogic", "--solvers", "plans"],
        "--solvers is tree in the file, plans in this sweep",
        "solver",
        "plans",
    );
    assert_eq!(added.len(), 1);
    assert_eq!(expected(&added[0]), solved(&["table1", "--solver", "plans"]));
    // `cirl sweep --solver` is not a flag (the sweep's are --solvers).
    let o = sweep_into(&scratch("solver-flag.csv"), &["table1", "--solver", "plans"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--solvers"), "{}", stderr(&o));
}

#[test]
fn a_rerun_with_another_human_model_refuses_then_appends() {
    let (_, added) = changed_setting(
        "human",
        &["table1", "--betas", "5", "--humans", "literal"],
        &["table1", "--betas", "5", "--humans", "irl"],
        "--humans is literal in the file, irl in this sweep",
        "human",
        "irl",
    );
    assert_eq!(added.len(), 1);
    assert!((expected(&added[0]) - 0.4555).abs() < 5e-5, "{:?}", added[0]);
    assert_eq!(expected(&added[0]), solved(&["table1", "--human", "irl"]));
}

#[test]
fn a_rerun_with_another_beta_refuses_then_appends() {
    let (first, added) = changed_setting(
        "beta",
        &["table1", "--betas", "5"],
        &["table1", "--betas", "2.5"],
        "--betas is 5 in the file, 2.5 in this sweep",
        "beta",
        "2.5",
    );
    assert_eq!((first.len(), added.len()), (2, 2));
    for r in &added {
        assert_eq!(expected(r), solved(&["table1", "--beta", "2.5", "--human", &r["human"]]));
    }
    // β is written as a number: 5.0 is the row of 5, which a rerun skips.
    let out = scratch("beta-spelling.csv");
    assert!(sweep_into(&out, &["table1", "--betas", "5"]).status.success());
    let before = std::fs::read_to_string(&out).unwrap();
    assert!(sweep_into(&out, &["table1", "--betas", "5.0"]).status.success());
    assert_eq!(std::fs::read_to_string(&out).unwrap(), before);
}

#[test]
fn a_rerun_with_another_prior_refuses_then_appends() {
    let (_, added) = changed_setting(
        "prior",
        &["table1", "--betas", "5"],
        &["table1", "--betas", "5", "--prior", "0.1,0.2,0.3,0.4"],
        "--prior/--priors is 0.25 0.25 0.25 0.25 in the file, 0.1 0.2 0.3 0.4 in this sweep",
        "prior",
        "0.1 0.2 0.3 0.4",
    );
    for r in &added {
        assert_eq!(expected(r), solved(&["table1", "--prior", "0.1,0.2,0.3,0.4", "--human", &r["human"]]));
    }
    let (_, added) = changed_setting(
        "priors",
        &["table1", "--betas", "5", "--priors", "0.5,0.5,0,0"],
        &["table1", "--betas", "5", "--priors", "0.4,0.6,0,0"],
        "--prior/--priors is 0.5 0.5 0 0 in the file, 0.4 0.6 0 0 in this sweep",
        "prior",
        "0.4 0.6 0 0",
    );
    for r in &added {
        assert_eq!(expected(r), solved(&["table1", "--prior", "0.4,0.6,0,0", "--human", &r["human"]]));
    }
}

#[test]
fn a_rerun_with_another_horizon_refuses_then_appends() {
    let (_, added) = changed_setting(
        "horizon",
        &["games/table1.json", "--betas", "5"],
        &["games/table1.json", "--betas", "5", "--horizon", "3"],
        "--horizon is 2 in the file, 3 in this sweep",
        "horizon",
        "3",
    );
    for r in &added {
        assert_eq!(expected(r), solved(&["games/table1.json", "--horizon", "3", "--human", &r["human"]]));
    }
    // The horizon of the game, given or not: --horizon 2 is the file's.
    let out = scratch("horizon-same.csv");
    assert!(sweep_into(&out, &["games/table1.json", "--betas", "5"]).status.success());
    let before = std::fs::read_to_string(&out).unwrap();
    assert!(sweep_into(&out, &["games/table1.json", "--betas", "5", "--horizon", "2"]).status.success());
    assert_eq!(std::fs::read_to_string(&out).unwrap(), before);
}

#[test]
fn a_rerun_with_another_selection_refuses_then_appends() {
    let base = ["buttons", "--betas", "5", "--humans", "pedagogic"];
    let (first, added) = changed_setting(
        "selection",
        &base,
        &[&base[..], &["--selection", "enumerated"]].concat(),
        "--selection is payoff in the file, enumerated in this sweep",
        "selection",
        "enumerated",
    );
    assert_eq!(first[0]["selection"], "payoff");
    assert_eq!(expected(&added[0]), solved(&["buttons", "--selection", "enumerated"]));
}

#[test]
fn a_rerun_with_another_gamma_h_refuses_then_appends() {
    let base = ["table1", "--betas", "5", "--humans", "irl"];
    let (first, added) = changed_setting(
        "gamma_h",
        &base,
        &[&base[..], &["--gamma-h", "0.5"]].concat(),
        "--gamma-h is 0.95 in the file, 0.5 in this sweep",
        "gamma_h",
        "0.5",
    );
    assert_ne!(expected(&first[0]), expected(&added[0]));
    assert_eq!(expected(&added[0]), solved(&["table1", "--human", "irl", "--gamma-h", "0.5"]));
    // γ_H is not a setting of the other models: their rows skip.
    let out = scratch("gamma-other.csv");
    assert!(sweep_into(&out, &["table1", "--betas", "5"]).status.success());
    let before = std::fs::read_to_string(&out).unwrap();
    assert!(sweep_into(&out, &["table1", "--betas", "5", "--gamma-h", "0.5"]).status.success());
    assert_eq!(std::fs::read_to_string(&out).unwrap(), before);
}

#[test]
fn a_rerun_with_another_memo_rule_refuses_then_appends() {
    let base = ["chefworld:seed?horizon=4", "--betas", "5", "--humans", "pedagogic"];
    let (first, added) = changed_setting(
        "memo",
        &base,
        &[&base[..], &["--memo-belief", "centre"]].concat(),
        "--memo-belief is first in the file, centre in this sweep",
        "memo_belief",
        "centre",
    );
    assert!((expected(&first[0]) - expected(&added[0])).abs() < 1e-9);
    assert_eq!(expected(&added[0]), solved(&["chefworld:seed?horizon=4", "--memo-belief", "centre"]));
}

#[test]
fn a_rerun_with_another_resolution_refuses_then_appends() {
    let base = ["buttons", "--betas", "5", "--humans", "pedagogic", "--solvers", "grid"];
    let (first, added) = changed_setting(
        "resolution",
        &base,
        &[&base[..], &["--resolution", "3"]].concat(),
        "--resolution is default in the file, 3 in this sweep",
        "resolution",
        "3",
    );
    assert_eq!(first[0]["resolution"], "default");
    assert_eq!(expected(&added[0]), solved(&["buttons", "--solver", "grid", "--resolution", "3"]));
}

#[test]
fn a_rerun_with_other_points_refuses_then_appends() {
    let base = ["table1", "--betas", "5", "--humans", "pedagogic", "--solvers", "pbvi", "--points", "16"];
    let (_, added) = changed_setting(
        "points",
        &base,
        &["table1", "--betas", "5", "--humans", "pedagogic", "--solvers", "pbvi", "--points", "4"],
        "--points is 16 in the file, 4 in this sweep",
        "points",
        "4",
    );
    assert_eq!(expected(&added[0]), solved(&["table1", "--solver", "pbvi", "--points", "4"]));
}

#[test]
fn a_rerun_with_other_simulations_refuses_then_appends() {
    let base = ["table1", "--betas", "5", "--humans", "pedagogic", "--solvers", "pomcp", "--simulations", "500"];
    let (first, added) = changed_setting(
        "simulations",
        &base,
        &["table1", "--betas", "5", "--humans", "pedagogic", "--solvers", "pomcp", "--simulations", "900"],
        "--simulations is 500 in the file, 900 in this sweep",
        "simulations",
        "900",
    );
    assert_eq!(expected(&first[0]), solved(&["table1", "--solver", "pomcp", "--simulations", "500"]));
    assert_eq!(expected(&added[0]), solved(&["table1", "--solver", "pomcp", "--simulations", "900"]));
    // The tree solver does not read --simulations: its rows skip.
    let out = scratch("simulations-tree.csv");
    assert!(sweep_into(&out, &["table1", "--betas", "5"]).status.success());
    let before = std::fs::read_to_string(&out).unwrap();
    assert!(sweep_into(&out, &["table1", "--betas", "5", "--simulations", "900", "--seed", "4"]).status.success());
    assert_eq!(std::fs::read_to_string(&out).unwrap(), before);
}

#[test]
fn a_rerun_with_another_seed_refuses_then_appends() {
    let base = ["table1", "--betas", "5", "--humans", "pedagogic", "--solvers", "pomcp", "--simulations", "500"];
    let (first, added) = changed_setting(
        "seed",
        &base,
        &[&base[..], &["--seed", "7"]].concat(),
        "--seed is 0 in the file, 7 in this sweep",
        "seed",
        "7",
    );
    assert_ne!(expected(&first[0]), expected(&added[0]));
    assert_eq!(expected(&added[0]), solved(&["table1", "--solver", "pomcp", "--simulations", "500", "--seed", "7"]));
}

#[test]
fn a_file_of_cirl_0_2_is_refused_and_still_plots() {
    // 0.2's rows: solver, human, beta, prior, expected and the values, nothing else.
    let csv = "solver,human,beta,prior,expected,value:0,2,1,value:1,0,2,value:2,1,1,value:2,0,2\n";
    let csv = csv.replace(
        "value:0,2,1,value:1,0,2,value:2,1,1,value:2,0,2",
        "\"value:0,2,1\",\"value:1,0,2\",\"value:2,1,1\",\"value:2,0,2\"",
    ) + "tree,literal,5,game,0.6954651412108924,0.9763526731613101,0.3281135003420917,0.49774568409964876,0.9796487072405191\n"
        + "tree,pedagogic,5,game,0.9727433036938299,0.9658379001471409,0.9796487072405192,0.9658379001471407,0.9796487072405192\n";
    let jsonl = "{\"solver\":\"tree\",\"human\":\"pedagogic\",\"beta\":\"5\",\"prior\":\"game\",\"expected\":0.9727433036938299,\"values\":{}}\n";
    for (name, text, fmt) in [("old.csv", csv.as_str(), "csv"), ("old.jsonl", jsonl, "jsonl")] {
        let out = scratch(name);
        std::fs::write(&out, text).unwrap();
        for extra in [&[][..], &["--append"][..]] {
            let o = sweep_into(&out, &[&["table1", "--betas", "5", "--format", fmt][..], extra].concat());
            assert_eq!(o.status.code(), Some(2), "{name}: {}", stderr(&o));
            let err = stderr(&o);
            assert!(err.contains("older version of cirl (0.2)") && err.contains("use a new --out file"), "{err}");
            assert_eq!(std::fs::read_to_string(&out).unwrap(), text, "{name}: untouched");
        }
        let fig = scratch(&format!("{name}.svg"));
        let o = cirl(&["plot", "value-vs-beta", out.to_str().unwrap(), "-o", fig.to_str().unwrap()]);
        assert!(o.status.success(), "{name}: {}", stderr(&o));
        assert!(svg_texts(&fig).iter().any(|t| t == "pedagogic (CIRL)"), "{name}");
    }
}

/// The tabular form of a compiled file game: equal exactly when every state, action,
/// objective, transition, reward, the prior, γ and the horizon agree.
fn tabular(game: &CompiledGame<cirl::game::TabularGame>) -> cirl::game::TabularGame {
    use cirl::game::{Label, TabularGame};
    TabularGame::from_compiled(game, |l: Label<'_, TabularGame>| match l {
        Label::State(_, s) | Label::Human(_, _, s) | Label::Robot(_, _, s) | Label::Objective(_, s) => s.clone(),
    })
    .unwrap()
}

#[test]
fn every_game_file_reads_the_same_as_version_1_and_as_version_2_with_a_dense_table() {
    use cirl::spec::file::Version;
    for name in ["buttons", "table1", "seed-chefworld"] {
        let path = game_file(&format!("{name}.json"));
        let text = std::fs::read_to_string(&path).unwrap();
        let original: cirl::spec::file::GameFile = serde_json::from_str(&text).unwrap();
        assert_eq!(original.format.as_deref(), Some(cirl::spec::file::FORMAT), "{name} is not a cirl-game/2 file");
        let game = cirl::spec::file::parse(&path, &text).unwrap().game;
        let t = tabular(&game);
        // The same file in both versions, every state's rewards as a dense table.
        for version in [Version::V1, Version::V2] {
            let mut v: serde_json::Value = serde_json::to_value(&original).unwrap();
            v["format"] = serde_json::json!(version.name());
            for st in t.states() {
                if st.terminal {
                    continue;
                }
                let j = original.states.iter().position(|s| s.name == st.name).unwrap();
                let table: Vec<Vec<Vec<f64>>> = match version {
                    Version::V2 => st.rewards.clone(),
                    _ => (0..st.robot_actions.len())
                        .map(|r| (0..st.human_actions.len()).map(|h| st.rewards[h][r].clone()).collect())
                        .collect(),
                };
                let state = v["states"][j].as_object_mut().unwrap();
                state.remove("rewards");
                state.remove("default_reward");
                state.insert("reward_table".into(), serde_json::json!(table));
            }
            let again = cirl::spec::file::parse(&path, &v.to_string()).unwrap().game;
            assert_eq!(tabular(&again), t, "{name} as {}", version.name());
            assert_eq!(again.tables().fingerprint(), game.tables().fingerprint());
        }
    }
}

#[test]
fn export_writes_version_2_and_a_version_1_file_exports_to_the_same_game() {
    // 0.2 wrote `cirl-game/1` here, each entry robot action first.
    let o = cirl(&["export", "table1", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    assert!(text.starts_with("{\n  \"format\": \"cirl-game/2\","), "{}", &text[..200.min(text.len())]);
    assert!(text.contains("{\n          \"human\": \"wait\",\n          \"robot\": \"add 0\","), "{}", &text[..900]);
    // The button game in version 1 with a dense table, robot action first: the export
    // is the same game in version 2.
    let v1 = scratch("buttons-v1.json");
    std::fs::write(
        &v1,
        r#"{"format": "cirl-game/1", "objectives": ["blue", "red"], "horizon": 2, "states": [
            {"name": "press", "human_actions": ["blue", "red"], "robot_actions": ["wait"], "next": "fetch"},
            {"name": "fetch", "human_actions": ["wait"], "robot_actions": ["blue", "red"], "next": "done",
             "reward_table": [[[1.0, 0.0]], [[0.0, 1.0]]]},
            {"name": "done", "terminal": true}]}"#,
    )
    .unwrap();
    let v2 = scratch("buttons-v2.json");
    let o = cirl(&["export", v1.to_str().unwrap(), "--json", "-o", v2.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let (a, b) =
        (cirl::spec::file::load(v1.to_str().unwrap()).unwrap(), cirl::spec::file::load(v2.to_str().unwrap()).unwrap());
    assert_eq!(a.tables().fingerprint(), b.tables().fingerprint());
    same_values(&a, &b, HumanModel::pedagogic(Boltzmann::new(3.0).unwrap()));
    same_values(
        &a,
        &CompiledGame::new(&Buttons::new(0.0).unwrap()).unwrap(),
        HumanModel::pedagogic(Boltzmann::new(3.0).unwrap()),
    );
    // The same table under `cirl-game/2` is in the wrong order: exit 2, and the axes named.
    let text = std::fs::read_to_string(&v1).unwrap().replace("cirl-game/1", "cirl-game/2");
    let bad = scratch("buttons-swapped.json");
    std::fs::write(&bad, text).unwrap();
    let o = cirl(&["check", bad.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains(
            "at $.states[1].reward_table: reward_table axis 0 (human actions) has length 2, expected 1: a cirl-game/2 \
             reward_table is [human action][robot action][objective]; 2 is the number of robot actions: are the \
             action axes swapped?"
        ),
        "{}",
        stderr(&o)
    );
}

#[test]
fn export_round_trips_and_writes_pomdps() {
    let out = scratch("buttons-export.json");
    let o = cirl(&["export", "buttons?salience=0.01", "--json", "-o", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let back = cirl::spec::file::load(out.to_str().unwrap()).unwrap();
    let built = CompiledGame::new(&Buttons::new(0.01).unwrap()).unwrap();
    same_values(&back, &built, HumanModel::pedagogic(Boltzmann::new(3.0).unwrap()));
    let o = cirl(&["export", "table1", "--pomdp", "literal", "--beta", "2.5"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    assert!(text.contains("discount:") && text.contains("states:"), "{}", &text[..200.min(text.len())]);
    // The game's names, not indices (0.2 wrote r0 … r3).
    assert!(text.contains("\nactions: wait add_0 add_1 add_2\n"), "{}", &text[..600.min(text.len())]);
}

/// The texts of an SVG's `<text>` elements, after checking that it parses as XML.
fn svg_texts(path: &std::path::Path) -> Vec<String> {
    let text = std::fs::read_to_string(path).unwrap();
    let doc = roxmltree::Document::parse(&text).expect("the figure is well-formed XML");
    assert_eq!(doc.root_element().tag_name().name(), "svg");
    doc.descendants()
        .filter(|n| n.has_tag_name("text"))
        .filter_map(|n| n.text().map(|t| t.trim().to_string()))
        .collect()
}

/// The x position of each `<text>` element of an SVG, by its text.
fn svg_text_x(path: &std::path::Path) -> Vec<(String, f64)> {
    let text = std::fs::read_to_string(path).unwrap();
    let doc = roxmltree::Document::parse(&text).unwrap();
    doc.descendants()
        .filter(|n| n.has_tag_name("text"))
        .filter_map(|n| Some((n.text()?.trim().to_string(), n.attribute("x")?.parse().ok()?)))
        .collect()
}

#[test]
fn value_against_beta_is_on_a_log_scale_with_a_light_grid() {
    // 0.2 spaced 0.5, 1, 2, 2.5, 5, 10 and rational evenly, and drew a dense minor grid.
    let sweep = scratch("log-t1.csv");
    let betas = "0.5,1,2,2.5,5,10,rational";
    let o = cirl(&[
        "sweep",
        "table1",
        "--betas",
        betas,
        "--humans",
        "literal,pedagogic",
        "--out",
        sweep.to_str().unwrap(),
        "-q",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let fig = scratch("log-t1.svg");
    let o = cirl(&["plot", "value-vs-beta", sweep.to_str().unwrap(), "-o", fig.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let xs = svg_text_x(&fig);
    let x = |label: &str| xs.iter().find(|(t, _)| t == label).unwrap_or_else(|| panic!("{label} in {xs:?}")).1;
    // Equal ratios are equal distances: 1→2 as 5→10, and 0.5→1; 2→2.5 is a third of that.
    let octave = x("2") - x("1");
    assert!(octave > 20.0);
    assert!((x("10") - x("5") - octave).abs() <= 1.5 && (x("1") - x("0.5") - octave).abs() <= 1.5, "{xs:?}");
    assert!(((x("2.5") - x("2")) / octave - 1.25f64.log2()).abs() < 0.02, "{xs:?}");
    // Rational is an end point past a gap, marked by a dotted line.
    assert!(x("rational") - x("10") > octave, "{xs:?}");
    let svg = std::fs::read_to_string(&fig).unwrap();
    assert!(svg.contains("stroke-dasharray") || svg.matches("<line").count() > 0);
    // A light grid: one faint line per labelled tick, no minor lines.
    let grid = svg.matches("<line opacity=\"0.12\"").count();
    assert!((7..=16).contains(&grid), "{grid} grid lines");
}

#[test]
fn figures_are_svg_with_their_series() {
    // Table 1 as a figure: a sweep, then its plot.
    let sweep = scratch("t1.csv");
    let o = cirl(&["sweep", "table1", "--humans", "literal,pedagogic,irl", "--out", sweep.to_str().unwrap(), "-q"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let fig = scratch("t1.svg");
    let o = cirl(&["plot", "value-vs-beta", sweep.to_str().unwrap(), "-o", fig.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let texts = svg_texts(&fig);
    for want in ["pedagogic (CIRL)", "literal, time-indexed (IRL)", "authors' IRL baseline", "rational", "2.5"] {
        assert!(texts.iter().any(|t| t == want), "{want:?} in {texts:?}");
    }
    // Figure 1 from one command.
    let fig = scratch("fig1.svg");
    let o =
        cirl(&["plot", "belief", "chefworld:seed?prior=0.2,0.8", "--objective", "soup", "-o", fig.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let texts = svg_texts(&fig);
    for want in ["pedagogic: P(soup)", "pedagogic: P(salad)", "literal: P(soup)", "literal: P(salad)"] {
        assert!(texts.iter().any(|t| t == want), "{want:?} in {texts:?}");
    }
    assert!(stderr(&o).contains("pedagogic: final P(soup) = 0.98"), "{}", stderr(&o));
    // A histogram of a simulation's returns.
    let sim = scratch("sim.jsonl");
    let o = cirl(&["simulate", "table1", "--episodes", "200"]);
    std::fs::write(&sim, &o.stdout).unwrap();
    let fig = scratch("hist.svg");
    let o = cirl(&["plot", "histogram", sim.to_str().unwrap(), "-o", fig.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let texts = svg_texts(&fig);
    assert!(texts.iter().any(|t| t == "200 episodes"));
    // The title says who played whom (0.2's said only "Returns of the simulated episodes").
    assert!(
        texts.iter().any(|t| t.starts_with("Returns: a robot that assumes ") && t.contains(" against the ")),
        "{texts:?}"
    );
}

#[cfg(unix)]
#[test]
fn fifos_and_devices_are_refused_by_name_not_waited_on() {
    let fifo = scratch("fifo-game.json");
    let made = std::process::Command::new("mkfifo").arg(&fifo).status();
    assert!(made.is_ok_and(|s| s.success()), "mkfifo {fifo:?}");
    let fifo = fifo.to_str().unwrap();
    for args in [vec!["check", fifo], vec!["plot", "histogram", fifo, "-o", "/dev/null"], vec!["check", "/dev/zero"]] {
        let o = cirl(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains("not a regular file"), "{args:?}: {}", stderr(&o));
    }
}

#[test]
fn a_built_in_key_given_twice_is_refused_by_name() {
    let o = cirl(&["check", "table1?prior=0.25,0.25,0.25,0.25&prior=1,0,0,0"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("\"prior\" is given twice"), "{}", stderr(&o));
    // Once is fine, and an unknown key is still named.
    assert_eq!(cirl(&["check", "table1?prior=1,0,0,0"]).status.code(), Some(0));
    let o = cirl(&["check", "table1?colour=red"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("colour"), "{}", stderr(&o));
}

#[test]
fn a_closed_stdout_is_a_clean_exit_on_every_subcommand_that_writes_to_it() {
    use std::process::Stdio;
    for args in [
        &["export", "table1", "--json"][..],
        &["export", "table1", "--pomdp", "literal"][..],
        &["check", "table1"][..],
        &["solve", "table1", "--json", "-q"][..],
        &["solve", "table1", "-q"][..],
        &["simulate", "table1", "--episodes", "2000"][..],
        &["simulate", "table1", "--episodes", "2000", "--format", "csv"][..],
    ] {
        // The reader goes away before the tool writes: every write to stdout fails.
        let mut child = Command::new(env!("CARGO_BIN_EXE_cirl"))
            .args(args)
            .current_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/.."))
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        drop(child.stdout.take());
        let o = child.wait_with_output().unwrap();
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(0), "{args:?}: {err}");
        assert!(!err.contains("panicked") && !err.contains("Broken pipe"), "{args:?}: {err}");
    }
}

#[test]
fn solve_json_says_whether_it_converged_as_a_boolean() {
    for solver in ["tree", "grid", "plans", "pomcp"] {
        let o = cirl(&["solve", "table1", "--solver", solver, "--simulations", "500", "--json", "-q"]);
        assert!(o.status.success(), "{solver}: {}", stderr(&o));
        let v: serde_json::Value = serde_json::from_str(stdout(&o).trim()).unwrap();
        assert_eq!(v["converged"], serde_json::Value::Bool(true), "{solver}: {v}");
        // The words of a converged solve do not read as a failure.
        let words = v["termination"].as_str().unwrap();
        assert!(!words.contains("not converged") && !words.contains("notconverged"), "{solver}: {words}");
    }
    let o = cirl(&["solve", "table1", "--json", "-q"]);
    let v: serde_json::Value = serde_json::from_str(stdout(&o).trim()).unwrap();
    assert_eq!(v["termination"], "converged; all 75 fixed-point runs converged");
}

#[test]
fn a_pomcp_solve_reports_its_action_by_name_and_its_search_time() {
    let o = cirl(&["solve", "table1", "--solver", "pomcp", "--simulations", "3000", "--json", "-q"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(stdout(&o).trim()).unwrap();
    let action = v["robot_action"].as_str().unwrap_or_else(|| panic!("no robot_action in {v}"));
    assert!(["wait", "add 0", "add 1", "add 2"].contains(&action), "{v}");
    let seconds = v["search_seconds"].as_f64().unwrap_or_else(|| panic!("no search_seconds in {v}"));
    assert!(seconds.is_finite() && seconds >= 0.0, "{v}");
    let o = cirl(&["solve", "table1", "--solver", "pomcp", "--simulations", "3000", "-q"]);
    assert!(stdout(&o).contains(&format!("robot's first action: {action} (searched in ")), "{}", stdout(&o));
    // The other solvers' JSON has neither (their policy is the answer).
    let v: serde_json::Value =
        serde_json::from_str(stdout(&cirl(&["solve", "table1", "--json", "-q"])).trim()).unwrap();
    assert!(v.get("robot_action").is_none() && v.get("search_seconds").is_none(), "{v}");
}

#[test]
fn a_sweep_checks_every_cell_before_it_runs_one() {
    // POMCP does not take the IRL baseline: the sweep refuses with the cell's name and
    // writes nothing, not even the cells before it.
    let grid =
        ["table1", "--solvers", "tree,pomcp", "--humans", "pedagogic,irl", "--betas", "5", "--simulations", "300"];
    for ext in ["csv", "jsonl"] {
        let out = scratch(&format!("unsupported.{ext}"));
        let o = sweep_into(&out, &[&grid[..], &["--format", ext]].concat());
        assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
        let err = stderr(&o);
        assert!(err.contains("(solver pomcp, human irl, β 5, prior 0.25 0.25 0.25 0.25)"), "{err}");
        assert!(err.contains("--skip-unsupported"), "{err}");
        for rust in ["TeamOptimal", "Exact solver", "PlanSolver", "--solver "] {
            assert!(!err.contains(rust), "{rust:?} in {err}");
        }
        assert!(!out.exists(), "a refused sweep writes nothing");
        // Asked to, it skips the cell with a row that records why, and solves the others.
        let o = sweep_into(&out, &[&grid[..], &["--format", ext, "--skip-unsupported"]].concat());
        assert!(o.status.success(), "{}", stderr(&o));
        let text = std::fs::read_to_string(&out).unwrap();
        let rows = sweep_rows(&out);
        assert_eq!(rows.len(), 4, "{text}");
        let skipped = row(&rows, &[("solver", "pomcp"), ("human", "irl")]);
        assert!(skipped["skipped"].contains("does not take the irl human model"), "{skipped:?}");
        assert!(!skipped.contains_key("expected"), "{skipped:?}");
        let solved_cell = row(&rows, &[("solver", "pomcp"), ("human", "pedagogic")]);
        assert!(!solved_cell.contains_key("skipped"), "{solved_cell:?}");
        // A rerun skips every row, the skipped one too; the figure leaves it out.
        let o = sweep_into(&out, &[&grid[..], &["--format", ext, "--skip-unsupported"]].concat());
        assert!(o.status.success(), "{}", stderr(&o));
        assert_eq!(std::fs::read_to_string(&out).unwrap(), text);
        let svg = scratch(&format!("unsupported-{ext}.svg"));
        let o = cirl(&["plot", "value-vs-beta", out.to_str().unwrap(), "-o", svg.to_str().unwrap()]);
        assert!(o.status.success(), "{}", stderr(&o));
    }
    // The coordinator takes only the pedagogic rational human.
    let o = sweep_into(&scratch("coordinator.csv"), &["table1", "--solvers", "coordinator", "--betas", "rational,5"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("(solver coordinator, human literal, β rational"), "{}", stderr(&o));
}

#[test]
fn game_file_and_parameter_messages_are_in_the_tools_words() {
    let text = std::fs::read_to_string(game_file("table1.json")).unwrap();
    let as_text = scratch("horizon-text.json");
    std::fs::write(&as_text, text.replace("\"horizon\": 2", "\"horizon\": \"3\"")).unwrap();
    let trailing = scratch("trailing.json");
    std::fs::write(&trailing, "{\"format\": \"cirl-game/1\", \"objectives\": [\"a\"],}").unwrap();
    let (as_text, trailing) = (as_text.to_str().unwrap(), trailing.to_str().unwrap());
    for (args, says) in [
        (&["check", as_text][..], "at $.horizon: invalid type: string \"3\", expected a non-negative integer"),
        (&["check", trailing][..], "at $: trailing comma"),
        (&["solve", "table1", "--solver", "pomcp", "--simulations", "0"][..], "--simulations 0 is out of range"),
        (&["solve", "table1", "--human", "irl", "--gamma-h", "2"][..], "--gamma-h 2 is out of range"),
    ] {
        let o = cirl(args);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        let err = stderr(&o);
        assert!(err.contains(says), "{args:?}: {says:?} in {err}");
        for rust in ["usize", "$.?", "parameter budget", "literal discount", "Rational`", "::"] {
            assert!(!err.contains(rust), "{args:?}: {rust:?} in {err}");
        }
    }
    // The literal POMDP's comment names the rule in words, not as a Rust value.
    let o = cirl(&["export", "table1", "--pomdp", "literal"]);
    let first = stdout(&o).lines().next().unwrap_or_default().to_string();
    assert!(first.ends_with("rule boltzmann:5") && !first.contains('{'), "{first}");
}

#[test]
fn each_setting_has_one_flag_per_subcommand() {
    // --prior would be overridden by --priors without a word: they are refused together.
    let o =
        sweep_into(&scratch("two-priors.csv"), &["table1", "--prior", "0.1,0.2,0.3,0.4", "--priors", "0.5,0.5,0,0"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--priors") && stderr(&o).contains("--prior"), "{}", stderr(&o));
    // The sweep picks solvers with --solvers only, and solve with --solver only.
    let flags = |sub: &str| -> Vec<String> {
        let o = cirl(&[sub, "--help"]);
        stdout(&o)
            .split_whitespace()
            .filter(|w| w.starts_with("--"))
            .map(|w| w.trim_end_matches([',', '.']).to_string())
            .collect()
    };
    let (sweep, solve) = (flags("sweep"), flags("solve"));
    assert!(sweep.contains(&"--solvers".to_string()) && !sweep.contains(&"--solver".to_string()), "{sweep:?}");
    assert!(solve.contains(&"--solver".to_string()) && !solve.contains(&"--solvers".to_string()), "{solve:?}");
    let o = sweep_into(&scratch("solver-pomcp.csv"), &["table1", "--solver", "pomcp"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
}

/// `cirl solve --given` solves for the game file's own human (its `human_policy` section):
/// a truthful answer to a query reveals θ, so the robot picks her object, V = 1 (by hand).
#[test]
fn solve_given_uses_the_files_human() {
    let file = scratch("query.json");
    std::fs::write(
        &file,
        r#"{"format": "cirl-game/2", "objectives": ["A", "B"], "horizon": 2, "states": [
  {"name": "ask", "human_actions": ["A", "B", "?"], "robot_actions": ["w"], "next": "pick"},
  {"name": "pick", "human_actions": ["-"], "robot_actions": ["A", "B"], "next": "done",
   "rewards": [{"robot": "A", "objective": "A", "reward": 1}, {"robot": "B", "objective": "B", "reward": 1}]},
  {"name": "done", "terminal": true}],
 "human_policy": {"rows": [
  {"state": "ask", "objective": "A", "policy": {"A": 1}},
  {"state": "ask", "objective": "B", "policy": {"B": 1}},
  {"state": "pick", "policy": [1]}]}}"#,
    )
    .unwrap();
    let path = file.to_str().unwrap();
    for solver in ["tree", "grid", "pomcp"] {
        let o = cirl(&["solve", path, "--given", "--solver", solver, "--simulations", "200", "--json"]);
        assert!(o.status.success(), "{}", stderr(&o));
        let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
        assert_eq!((v["human"].as_str(), v["expected"].as_f64()), (Some("given"), Some(1.0)), "{solver}");
        assert!(v["beta"].is_null());
    }
    let o = cirl(&["solve", path, "--given"]);
    assert!(stdout(&o).contains("given human"), "{}", stdout(&o));
    // With no human named, the file's own human is the default; naming one overrides it.
    for (args, human) in
        [(&[][..], "given"), (&["--beta", "2"][..], "pedagogic"), (&["--human", "literal"][..], "literal")]
    {
        let o = cirl(&[&["solve", path, "--json"][..], args].concat());
        let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
        assert_eq!(v["human"].as_str(), Some(human), "{args:?}");
    }
    // A game without a human of its own, and --given with --beta, are input errors.
    let o = cirl(&["solve", "table1", "--given"]);
    assert!(!o.status.success() && stderr(&o).contains("no human of its own"), "{}", stderr(&o));
    assert!(!cirl(&["solve", path, "--given", "--beta", "2"]).status.success());
}

/// A built-in with a hand-written human of its own (RedBlue's, from Shah et al.'s code) is
/// solved for her when no human is named: she shows her colour at the fork, and the robot
/// that waits for it earns γ + γ² = 1.71 (by hand).
#[test]
fn solve_builtin_uses_its_own_human() {
    let o = cirl(&["solve", "redblue", "--json"]);
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(v["human"].as_str(), Some("given"));
    assert!((v["expected"].as_f64().unwrap() - 1.71).abs() < 1e-12, "{v}");
    let o = cirl(&["solve", "games/redblue.json", "--given", "--json"]);
    let w: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(w["expected"], v["expected"], "the game file's human is the built-in's");
    let o = cirl(&["solve", "table1", "--json"]);
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!((v["human"].as_str(), v["beta"].as_str()), (Some("pedagogic"), Some("5")));
    // `cirl check` says which games have a human of their own.
    assert!(stdout(&cirl(&["check", "redblue"])).contains("own human           given as data (stationary)"));
    assert!(!stdout(&cirl(&["check", "table1"])).contains("own human"));
}

/// `cirl simulate` on a game with a human of its own plays her, against the robot that
/// assumes her, unless a robot, a human or a β is named: RedBlue's earns γ + γ² in every
/// episode (by hand), and rows say who played, a given human with no β.
#[test]
fn simulate_plays_the_games_own_human() {
    let o = cirl(&["simulate", "redblue", "--episodes", "20"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(stdout(&o).lines().count(), 20);
    for line in stdout(&o).lines() {
        let v: serde_json::Value = serde_json::from_str(line).unwrap();
        assert_eq!((v["robot"].as_str(), v["human"].as_str()), (Some("given"), Some("given")));
        assert!(v["beta"].is_null() && (v["return"].as_f64().unwrap() - 1.71).abs() < 1e-12, "{v}");
    }
    let o = cirl(&["simulate", "redblue", "--episodes", "2", "--human", "uniform"]);
    let v: serde_json::Value = serde_json::from_str(stdout(&o).lines().next().unwrap()).unwrap();
    assert_eq!(
        (v["robot"].as_str(), v["human"].as_str(), v["beta"].as_str()),
        (Some("pedagogic"), Some("uniform"), Some("5"))
    );
    let o = cirl(&["simulate", "table1", "--given"]);
    assert!(!o.status.success() && stderr(&o).contains("no human of its own"), "{}", stderr(&o));
    // Her rows plot with a title that gives no β to a human who has none.
    for (format, name) in [("csv", "given.csv"), ("jsonl", "given.jsonl")] {
        let (sim, fig) = (scratch(name), scratch(&format!("{name}.svg")));
        let o = cirl(&["simulate", "redblue", "--episodes", "5", "--format", format]);
        std::fs::write(&sim, o.stdout).unwrap();
        let o = cirl(&["plot", "histogram", sim.to_str().unwrap(), "-o", fig.to_str().unwrap()]);
        assert!(o.status.success(), "{}", stderr(&o));
        let texts = svg_texts(&fig);
        assert!(texts.iter().any(|t| t.ends_with("given against the given human")), "{format}: {texts:?}");
    }
}

/// A game's own human is the default only while nothing about the human is named: a
/// selection or a γ_H names the pedagogic or the IRL model, and a new horizon rebuilds her
/// (RedBlue with horizon 3 still waits twice and fetches at the last turn: γ + γ², by
/// hand).
#[test]
fn the_own_human_gives_way_to_a_named_model_and_follows_the_horizon() {
    let human = |args: &[&str]| {
        let o = cirl(&[&["solve", "redblue", "--json"][..], args].concat());
        assert!(o.status.success(), "{args:?}: {}", stderr(&o));
        let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
        (v["human"].as_str().unwrap().to_string(), v["expected"].as_f64().unwrap())
    };
    assert_eq!(human(&["--selection", "payoff"]).0, "pedagogic");
    assert_eq!(human(&["--gamma-h", "0.9"]).0, "pedagogic");
    let (who, value) = human(&["--horizon", "3"]);
    assert!(who == "given" && (value - 1.71).abs() < 1e-12, "{who} {value}");
    // With horizon 2 her colour comes too late: the robot fetches a guess at once (0.5)
    // and she takes hers at the fork (γ·1), by hand.
    assert!((human(&["--horizon", "2"]).1 - (0.5 + 0.9)).abs() < 1e-12);
    let o = cirl(&["solve", "redblue", "--given", "--selection", "payoff"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
}
