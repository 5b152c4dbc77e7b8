//! The memory budget bounds the process, not only the counters: a computation stopped by
//! its budget B has not grown the resident set much past B (peak RSS, `VmHWM` of
//! /proc/self/status). Each case runs in a child process of its own (this test binary,
//! run again with `CIRL_RSS_CASE` set), so that its peak is its own.

use std::process::Command;

use cirl::game::{CirlGame, CompileOptions, CompiledGame};
use cirl::limits::Limits;
use cirl::pomdp::Pomdp;

/// The peak resident set of this process so far, in bytes (Linux).
fn peak_rss() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

const BUDGET: u64 = 128 << 20;

/// Runs `case` in a child process and returns its peak RSS (None off Linux), after
/// checking that the case ended as it should.
fn peak_of(case: &str) -> Option<u64> {
    let exe = std::env::current_exe().unwrap();
    let out = Command::new(exe)
        .args(["--exact", "child_process_entry", "--nocapture", "--test-threads=1"])
        .env("CIRL_RSS_CASE", case)
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{case}: {text}\n{}", String::from_utf8_lossy(&out.stderr));
    let line = text.lines().find_map(|l| l.strip_prefix("peak "))?;
    line.trim().parse().ok()
}

/// A chain without end: state n leads to n + 1, forever, each state a vector of 32 words
/// (so that memory, not the count of states, binds first). Compiling it discovers states
/// until the budget stops it.
struct EndlessChain;

impl CirlGame for EndlessChain {
    type State = [u64; 32];
    type HumanAction = u8;
    type RobotAction = u8;
    type Objective = u8;
    type Reward = f64;
    fn initial_state(&self) -> [u64; 32] {
        [0; 32]
    }
    fn objectives(&self) -> Vec<u8> {
        vec![0, 1]
    }
    fn prior(&self) -> Vec<f64> {
        vec![0.5, 0.5]
    }
    fn human_actions(&self, _: &[u64; 32]) -> Vec<u8> {
        vec![0, 1]
    }
    fn robot_actions(&self, _: &[u64; 32]) -> Vec<u8> {
        vec![0]
    }
    fn transition(&self, s: &[u64; 32], _: &u8, _: &u8) -> Vec<([u64; 32], f64)> {
        let mut next = *s;
        next[0] += 1;
        vec![(next, 1.0)]
    }
    fn reward(&self, _: &[u64; 32], h: &u8, _: &u8, theta: &u8) -> f64 {
        f64::from(u8::from(h == theta))
    }
    fn discount(&self) -> f64 {
        0.9
    }
    fn horizon(&self) -> Option<usize> {
        None
    }
}

/// The entry point of the child processes; in the parent's run it has nothing to do.
#[test]
fn child_process_entry() {
    let Ok(case) = std::env::var("CIRL_RSS_CASE") else { return };
    let limits = Limits::default().with_memory(BUDGET).unwrap();
    let budget = |e: cirl::Error| assert!(matches!(e, cirl::Error::BudgetExceeded { .. }), "{case}: {e}");
    match case.as_str() {
        // Four states, three actions, four observations, all uniform: the belief stays
        // uniform, so each turn to go is one new frame, and `usize::MAX` turns grow the
        // stack until the budget stops it.
        "pomdp" => {
            let text = "discount: 0.95\nvalues: reward\nstates: 4\nactions: 3\nobservations: 4\nstart: uniform\n\
                        T: * : * : * 0.25\nO: * : * : * 0.25\nR: * : * : * : * 1.0\n";
            let model = Pomdp::parse(text, &Limits::default()).unwrap();
            budget(model.value(usize::MAX, &limits).unwrap_err());
        }
        "chain" => {
            let options = CompileOptions::default().with_limits(limits);
            budget(CompiledGame::with_options(&EndlessChain, options).unwrap_err());
        }
        #[cfg(feature = "spec")]
        "file" => {
            // One state, 3000 × 3000 actions and 200 objectives: 1.8·10^9 rewards (14 GB)
            // from a file of about 100 KB, read on the default budget.
            let names = |p: &str, n: usize| (0..n).map(|i| format!("\"{p}{i}\"")).collect::<Vec<_>>().join(",");
            let text = format!(
                "{{\"format\": \"cirl-game/1\", \"objectives\": [{}], \"discount\": 0.9, \"horizon\": 1, \
                 \"states\": [{{\"name\": \"s\", \"human_actions\": [{}], \"robot_actions\": [{}], \"next\": \"s\"}}]}}",
                names("o", 200),
                names("h", 3000),
                names("r", 3000)
            );
            let e = cirl::spec::file::parse("huge.json", &text).err().expect("the huge game is refused");
            assert!(e.message.contains("budget"), "{e}");
        }
        other => panic!("no case {other}"),
    }
    if let Some(peak) = peak_rss() {
        println!("peak {peak}");
    }
}

fn check(case: &str, allowed: u64) {
    let Some(peak) = peak_of(case) else { return }; // not Linux: the child's error is the test
    assert!(peak <= allowed, "{case}: peak RSS {} MiB, allowed {} MiB", peak >> 20, allowed >> 20);
}

#[test]
fn an_endless_pomdp_expectimax_stops_within_its_memory_budget() {
    check("pomdp", BUDGET + (256 << 20));
}

#[test]
fn compiling_an_endless_chain_stops_within_its_memory_budget() {
    // 0.2 peaked at 4.1 GB resident under its 4 GiB budget.
    check("chain", BUDGET + (256 << 20));
}

#[cfg(feature = "spec")]
#[test]
fn a_short_file_asking_for_huge_tables_is_refused_before_they_grow() {
    // 0.2's tool was killed by the OOM killer at 8 GB on this file; the budget is the
    // default one, and nothing of the tables is built.
    check("file", 256 << 20);
}
