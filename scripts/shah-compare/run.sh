#!/usr/bin/env bash
# Reference values from Shah et al.'s assistance-games code (commit 7b59ba1):
# their exact VI and PBVI on RedBlue, Wormy Apples, Meal Choice and Wardrobe,
# plus two finite-horizon belief-tree checks. See README.md. Not run in CI.
#
# Prints one JSON line per (game, params, solver) on stdout; logs go to $WORK/logs.
# Environment:
#   SHAH_SRC            their code: a git repo (bare or not) holding 7b59ba1, or a
#                       directory of its files; unset = git clone from GitHub
#   SHAH_WORK           work directory (default: a new /tmp/shah-compare.XXXXXX)
#   SHAH_VENV           venv to create or reuse (default: $SHAH_WORK/venv)
#   SHAH_PYTHON         interpreter for the venv (default: python3.11)
#   SHAH_SEEDS          PBVI seeds (default: "0 1 2 3 4")
#   SHAH_EXACT_TIMEOUT  seconds per exact-VI run (default: 600)
#   SHAH_MEM_KB         address-space cap per run, KiB (default: 8000000)
#   SHAH_ONLY           extended regex on "GAME PARAMS SOLVER" to pick runs
#   SHAH_EXACT_ALL=1    also try exact VI on the Meal Choice feedback_time variants
set -euo pipefail

HERE=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
COMMIT=7b59ba1
URL=https://github.com/HumanCompatibleAI/assistance-games
WORK=${SHAH_WORK:-$(mktemp -d /tmp/shah-compare.XXXXXX)}
VENV=${SHAH_VENV:-$WORK/venv}
PY=${SHAH_PYTHON:-python3.11}
SEEDS=${SHAH_SEEDS:-0 1 2 3 4}
EXACT_TIMEOUT=${SHAH_EXACT_TIMEOUT:-600}
MEM_KB=${SHAH_MEM_KB:-8000000}
ONLY=${SHAH_ONLY:-.}
SRC=$WORK/assistance-games
LOGS=$WORK/logs
mkdir -p "$WORK" "$LOGS"
say() { echo "shah-compare: $*" >&2; }

# 1. Their code at 7b59ba1, fresh, then our patches.
rm -rf "$SRC"; mkdir -p "$SRC"
if [ -z "${SHAH_SRC:-}" ]; then
  say "cloning $URL"
  rm -rf "$WORK/clone"
  git clone -q "$URL" "$WORK/clone"
  git -C "$WORK/clone" archive "$COMMIT" | tar -x -C "$SRC"
elif git -C "$SHAH_SRC" rev-parse -q --verify "$COMMIT^{commit}" >/dev/null 2>&1; then
  say "extracting $COMMIT from $SHAH_SRC"
  git -C "$SHAH_SRC" archive "$COMMIT" | tar -x -C "$SRC"
else
  say "copying files from $SHAH_SRC (taken to be $COMMIT)"
  cp -r "$SHAH_SRC"/. "$SRC"; rm -rf "$SRC/.git"
fi
for p in "$HERE"/patches/*.diff; do
  say "applying $(basename "$p")"
  patch -s -p1 -N -d "$SRC" < "$p"
done

# 2. The venv (pinned; ecos because cvxpy >= 1.6 no longer brings it, and their
#    pruning LP asks for ECOS first; lark-parser because envs import parser.py).
if [ ! -x "$VENV/bin/python" ]; then
  say "creating venv $VENV"
  "$PY" -m venv "$VENV"
fi
"$VENV/bin/pip" install -q --disable-pip-version-check -r "$HERE/requirements.txt"

export PYTHONPATH="$SRC/src:$HERE" PYTHONWARNINGS=ignore PYTHONDONTWRITEBYTECODE=1

# 3. The runs. Each in its own process, with a time and memory cap; a run that
#    does not finish still prints a line, with value null and its status.
n=0
run() {  # run TIMEOUT SCRIPT GAME PARAMS [SOLVER [SEED]]
  local tmo=$1 script=$2 game=$3 params=$4 solver=${5:-} seed=${6:-}
  local label="$game $params ${solver:-$script}"
  [[ "$label" =~ $ONLY ]] || return 0
  n=$((n + 1))
  local log="$LOGS/$n-$game-${solver:-${script%.py}}${seed:+-s$seed}"
  local t0 rc=0 out
  t0=$(date +%s.%N)
  out=$( (ulimit -v "$MEM_KB"; timeout "$tmo" "$VENV/bin/python" "$HERE/$script" "$game" "$params" $solver $seed) \
         2> "$log.err" ) || rc=$?
  if [ $rc -eq 0 ] && [ -n "$out" ]; then
    echo "$out"
  else
    local secs status
    secs=$(echo "$(date +%s.%N) - $t0" | bc)
    if [ $rc -eq 124 ]; then status="timeout after ${tmo}s"
    else status="exit $rc: $(grep -v '^ ' "$log.err" | grep -E 'Error|Killed' | tail -1 | tr -d '"\\')"; fi
    local progress
    progress=$(grep -E 'Iteration|alpha vectors' "$log.err" | tail -2 | tr '\n' ';' | tr -d '"\\')
    printf '{"game": "%s", "params": %s, "solver": "%s", "value": null, "seconds": %.1f, "status": "%s", "progress": "%s"}\n' \
      "$game" "$params" "${solver:-$script}" "$secs" "$status" "$progress"
  fi
}

checks() {  # the two independent finite-horizon values (tree.py, tree_pomdp.py)
  run 600 tree.py "$1" "$2"
  run 600 tree_pomdp.py "$1" "$2"
}
exact() { run "$EXACT_TIMEOUT" driver.py "$1" "$2" exact; }
pbvis() { for s in $SEEDS; do run 3600 driver.py "$1" "$2" pbvi "$s"; done; }

say "writing logs to $LOGS"
for g in 'redblue|{}' 'worms|{}' 'worms|{"two_phase": true}' 'mealchoice|{}' 'wardrobe|{}'; do
  game=${g%%|*}; params=${g#*|}
  checks "$game" "$params"; exact "$game" "$params"; pbvis "$game" "$params"
done
for ft in 1 2 4 5 6; do
  params="{\"feedback_time\": $ft}"
  checks mealchoice "$params"
  [ "${SHAH_EXACT_ALL:-0}" = 1 ] && exact mealchoice "$params"
  pbvis mealchoice "$params"
done
say "done ($n runs)"
