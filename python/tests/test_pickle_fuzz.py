"""Hostile pickles: a pickled game or solution whose payload was tampered with reads back
or raises a typed error, and never panics (a Rust panic reaches Python as
`pyo3_runtime.PanicException`, a `BaseException`, which these tests do not catch)."""

import os
import random
import re

import cirl
from cirl import errors

# At least 3,000 mutations per type; 12,000 with CIRL_FULL_TESTS=1 (CI sets it).
CASES = 12_000 if os.environ.get("CIRL_FULL_TESTS") else 3000

HOSTILE = ["0", "1", "2", "-1", "3", "18446744073709551615", "4294967295", "1e308", "-1e308", "0.5", "1.5"]
NUMBER = re.compile(r"-?\d[\d.eE+-]*")


def mutations(text, n, seed):
    """`n` copies of `text`, each with one number replaced by a hostile one."""
    rng = random.Random(seed)
    spans = [m.span() for m in NUMBER.finditer(text)]
    for _ in range(n):
        a, b = rng.choice(spans)
        yield text[:a] + rng.choice(HOSTILE) + text[b:]


def survives(restore, args, text_at, n, seed):
    """Calls `restore` on `n` mutations of the text at position `text_at` of `args`; returns
    how many were refused with a typed error."""
    refused = 0
    for bad in mutations(args[text_at], n, seed):
        tampered = args[:text_at] + (bad,) + args[text_at + 1:]
        try:
            restore(*tampered)
        except (errors.CirlError, ValueError, TypeError, OverflowError):
            refused += 1
    return refused


def test_tampered_pickles_are_values_or_typed_errors():
    game = cirl.Game.builtin("table1")
    human = cirl.Human.pedagogic(2.5)
    restore, args = game.__reduce__()
    assert survives(restore, args, 0, CASES, 1) > 0
    for seed, solver in enumerate(["tree", "grid", "plans"], start=2):
        kwargs = {"resolution": 3} if solver == "grid" else {}
        sol = cirl.solve(game, human, solver, **kwargs)
        restore, args = sol.__reduce__()
        assert survives(restore, args, 3, CASES, seed) > 0, solver
