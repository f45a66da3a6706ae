#!/usr/bin/env python3
"""Adversarial certifier run against the exact oracle: cases, false valids, undecided per generator.

Every step is certified both ways (fast predicate and full certificate); the exact-arithmetic
oracle of tests/python/certifier_oracle.py checks every step said valid. False valids must be 0.
Writes benchmarks/results/bench_certifier_adversarial_seed<SEED>.json.

    python benchmarks/bench_certifier_adversarial.py [--cases 1000000] [--seed 0]
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from dataclasses import asdict
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests" / "python"))

from certifier_oracle import run_suite


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", type=int, default=20_000)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--certify-every", type=int, default=1, help="full certificate on every n-th step")
    parser.add_argument("--margin-every", type=int, default=25, help="margins against exact slacks on every n-th step")
    args = parser.parse_args()
    start = time.perf_counter()
    tallies = run_suite(args.cases, seed=args.seed, certify_every=args.certify_every, margin_every=args.margin_every)
    elapsed = time.perf_counter() - start
    header = f"{'generator':18} {'cases':>8} {'violations':>10} {'valid':>7} {'undecided':>9} {'false valid':>11} "
    print(
        header
        + f"{'asymmetric':>10} {'inconsistent':>12} {'margins':>8} {'worst err':>10} {'rel err':>9} "
        + f"{'lower excess':>12}"
    )
    for name, t in tallies.items():
        print(
            f"{name:18} {t.cases:8} {t.violations:10} {t.valid:7} {t.undecided:9} {t.false_valid:11} "
            f"{t.asymmetric:10} {t.inconsistent:12} {t.margins_checked:8} {t.worst_margin_error:10.2e} "
            f"{t.worst_relative_margin_error:9.2e} {t.worst_lower_excess:12.2e}"
        )
    total_false = sum(t.false_valid for t in tallies.values())
    worst = max(t.worst_margin_error for t in tallies.values())
    relative = max(t.worst_relative_margin_error for t in tallies.values())
    excess = max(t.worst_lower_excess for t in tallies.values())
    print(
        f"{sum(t.cases for t in tallies.values())} steps in {elapsed:.1f} s; false valids: {total_false}; worst margin "
        f"error {worst:.2e} ({relative:.2e} of the scale); margin_lower never above the exact slack "
        f"(closest: {-excess:.2e} below)"
    )
    out = Path(__file__).resolve().parent / "results"
    out.mkdir(exist_ok=True)
    (out / f"bench_certifier_adversarial_seed{args.seed}.json").write_text(
        json.dumps({"seconds": elapsed, "generators": {k: asdict(v) for k, v in tallies.items()}}, indent=2)
    )
    return 1 if total_false or excess > 0 else 0


if __name__ == "__main__":
    raise SystemExit(main())
