#!/usr/bin/env bash
# Golden runs: every deterministic example and `cirl` tool run that CI makes, one block
# per run, with its exit code. tests/golden/runs.txt holds what 0.2.0 printed; CI diffs
# this script's output against it (`bash tests/golden/runs.sh | diff tests/golden/runs.txt -`).
# A change that alters the output on purpose regenerates the file in the same commit and
# says why. `growth` prints timings, so it is not here.
cd "$(dirname "$0")/../.."
set -uo pipefail
run() { echo "### $*"; "$@" 2>&1; echo "### exit $?"; }
ex() { run cargo run --locked --release --quiet --example "$@"; }
# The chefworld front end reads clap and cirl::spec.
chef() { run cargo run --locked --release --quiet --features clap,spec --example chefworld "$@"; }
for e in table1 figure1 custom_game; do ex $e; done
# custom_rule checks its rule with cirl::testing.
run cargo run --locked --release --quiet --features proptest --example custom_rule
for e in scaling pomcp equilibria misspecification; do ex $e; done
for s in plans coordinator; do ex table1 -- --solver $s; done
ex pomcp_estimates -- --quick
chef
chef -- --variant counts --beta 2.5
chef -- --variant counts --recipes '0,2,1;1,0,2' --cap 2 --horizon 2 --beta rational --human literal
chef -- --variant seed --recipes salad,soup --horizon 3 --prior 0.8,0.2 --selection uniform --discount 0.9
for s in plans pbvi; do chef -- --solver $s --beta 2.5; done
chef -- --solver coordinator --beta rational --variant counts
chef -- --solver plans --human literal --variant counts
chef -- --solver pbvi --points 16 --resolution 3 --variant counts --discount 0.9 --horizon none --beta rational
chef -- --solver grid --resolution 16
chef -- --solver grid --discount 0.9 --horizon none --selection literal
chef -- --solver pomcp --simulations 50000 --seed 3
chef -- --solver pomcp --variant counts --human literal --beta rational --simulations 20000
chef -- --horizon 8 --memo-belief centre
c() { run cargo run --locked --release --quiet -p cirl-cli -- "$@"; }
for g in games/*.json; do
  c check $g
  for h in pedagogic literal irl; do c solve $g --human $h --json; done
done
c solve games/table1.json --beta 5
c solve games/table1.json --beta 2.5 --solver plans --json
c simulate games/table1.json --robot literal --human pedagogic --episodes 500 --format csv
c simulate games/table1.json --robot pedagogic --human pedagogic --episodes 300 --format csv --seed 7
