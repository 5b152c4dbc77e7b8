//! The memory budget bounds the process, not only the counters: a computation stopped by
//! its budget B has not grown the resident set much past B (peak RSS, `VmHWM` of
//! /proc/self/status). One test per binary, so that nothing else runs in the process.

use cirl::limits::Limits;
use cirl::pomdp::Pomdp;

/// The peak resident set of this process so far, in bytes (Linux).
fn peak_rss() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

#[test]
fn an_endless_pomdp_expectimax_stops_within_its_memory_budget() {
    // Four states, three actions, four observations, all uniform: the belief stays
    // uniform, so each turn to go is one new frame, and `usize::MAX` turns grow the stack
    // until the budget stops it.
    let text = "discount: 0.95\nvalues: reward\nstates: 4\nactions: 3\nobservations: 4\nstart: uniform\n\
                T: * : * : * 0.25\nO: * : * : * 0.25\nR: * : * : * : * 1.0\n";
    let model = Pomdp::parse(text, &Limits::default()).unwrap();
    let budget = 128u64 << 20;
    let limits = Limits::default().with_memory(budget).unwrap();
    let e = model.value(usize::MAX, &limits).unwrap_err();
    assert!(matches!(e, cirl::Error::BudgetExceeded { .. }), "{e}");
    let Some(peak) = peak_rss() else { return }; // not Linux: the error above is the test
    assert!(peak <= budget + (256 << 20), "peak RSS {} MiB under a {} MiB budget", peak >> 20, budget >> 20);
}
