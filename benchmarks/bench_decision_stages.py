#!/usr/bin/env python3
"""How often each stage of the deformation predicate decides (docs/safety.md#exact-decisions).

For every shipped scenario: the optimal A* plan (with its searches' every step check) and the
certification of the plan found, with mccd's stage counters on. Then the adversarial certifier
suite's steps (tests/python/certifier_oracle.py), both directions, fast predicate and full
certificate. Prints one row per input; writes benchmarks/results/bench_decision_stages.{csv,json}.

    python benchmarks/bench_decision_stages.py [--time-limit 10] [--adversarial 20000]
"""

from __future__ import annotations

import argparse
import sys
import time

import mccd
from cpp_bench import ROOT, write_results
from mccd.planning import plan, plan_result_to_plan
from mccd.verify import verify_plan

STAGES = ("filter", "tracked", "exact_ends", "exact_roots")


def counted(work) -> tuple[dict[str, int], float]:
    mccd.reset_decision_stage_counts()
    mccd.set_decision_stage_counting(True)
    start = time.perf_counter()
    try:
        work()
    finally:
        mccd.set_decision_stage_counting(False)
    return mccd.decision_stage_counts(), time.perf_counter() - start


def row(name: str, what: str, counts: dict[str, int], seconds: float) -> dict[str, object]:
    total = sum(counts.values())
    out: dict[str, object] = {"input": name, "work": what, "verdicts": total, "seconds": round(seconds, 3)}
    for stage in STAGES:
        out[stage] = counts[stage]
    for stage in STAGES:
        out[f"{stage}_fraction"] = counts[stage] / total if total else 0.0
    return out


def scenario_rows(time_limit: float) -> list[dict[str, object]]:
    rows = []
    for path in sorted((ROOT / "scenarios").glob("*.toml")):
        scenario = mccd.load_scenario(path)
        results = {}

        def search(scenario=scenario, results=results) -> None:
            results["plan"] = plan(scenario, time_limit=time_limit, progress=False)

        counts, seconds = counted(search)
        result = results["plan"]
        rows.append(row(path.stem, f"plan ({result.status})", counts, seconds))
        if result.has_plan:
            found = plan_result_to_plan(scenario, result)
            counts, seconds = counted(lambda scenario=scenario, found=found: verify_plan(scenario, found))
            rows.append(row(path.stem, "certify the plan", counts, seconds))
    return rows


def adversarial_rows(n: int) -> list[dict[str, object]]:
    sys.path.insert(0, str(ROOT / "tests" / "python"))
    import numpy as np

    from certifier_oracle import GENERATORS, SCALES, checker_for

    rng = np.random.default_rng(0)
    cases = [GENERATORS[i % len(GENERATORS)](rng, SCALES[(i // len(GENERATORS)) % len(SCALES)]) for i in range(n)]
    checkers = [checker_for(case) for case in cases]
    rows = []
    for what, check in (
        (
            "fast predicate, both directions",
            lambda ch, c: (ch.is_valid_step(c.frm, c.to), ch.is_valid_step(c.to, c.frm)),
        ),
        ("full certificate", lambda ch, c: ch.certify_step(c.frm, c.to)),
    ):
        counts, seconds = counted(lambda check=check: [check(ch, c) for ch, c in zip(checkers, cases, strict=True)])
        rows.append(row(f"adversarial suite ({n} steps)", what, counts, seconds))
    return rows


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--time-limit", type=float, default=10.0, help="each scenario's A* budget (s)")
    parser.add_argument("--adversarial", type=int, default=20000, help="adversarial steps")
    args = parser.parse_args()
    rows = scenario_rows(args.time_limit) + adversarial_rows(args.adversarial)
    header = f"{'input':<34}{'work':<34}{'verdicts':>10}" + "".join(f"{s:>13}" for s in STAGES)
    print("deformation verdicts by the stage that gave them (fraction of all)")
    print(header)
    print("-" * len(header))
    for r in rows:
        cells = "".join(f"{r[s]:>8} {100 * r[f'{s}_fraction']:>3.0f}%" for s in STAGES)
        print(f"{r['input']:<34}{r['work']:<34}{r['verdicts']:>10}{cells}")
    write_results("bench_decision_stages", rows, {"time_limit_s": args.time_limit, "adversarial": args.adversarial})
    return 0


if __name__ == "__main__":
    sys.exit(main())
