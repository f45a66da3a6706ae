"""The planners of the benchmark: their names, which are anytime, and resolving a user's list.

Benchmark names are ``astar-8`` and ``astar-4`` (the grid A* with 8 or 4 moves,
``docs/planning.md#grid-and-moves``) and the OMPL planners under their ``mccd.plan`` names
(``ompl-rrtstar``, ...); which OMPL planners exist and which are anytime is the C++ core's
(``_core.OmplPlanner``, ``_core.is_anytime``).

A name may carry a variant after ``+``:

- ``astar-8+refine``: the 8-move A* plan refined off the grid as ``mccd run`` does
  (``mccd.refine_if_joint``, ``docs/planning.md#refinement``);
- ``astar-8+simplify``: the 8-move A* plan through OMPL's PathSimplifier for
  :data:`SIMPLIFY_BUDGET_S` (the same certified motion validator): the refinement baseline;
- ``ompl-<name>+uniform``: the OMPL planner with uniform leader samples instead of the default
  deformation-aware sampler (``_core.OmplSampler``).

The A* variants are in "all"; the uniform ones are asked for by name.
"""

from __future__ import annotations

from collections.abc import Iterable

from mccd import _core, planning
from mccd._core import ErrorCode
from mccd.planning import ASTAR, OMPL_PREFIX

__all__ = [
    "ASTAR_MAX_MEMORY_MB",
    "ASTAR_PLANNERS",
    "ASTAR_VARIANTS",
    "KNOWN_OMPL",
    "REFINE",
    "SIMPLIFY",
    "SIMPLIFY_BUDGET_S",
    "UNIFORM",
    "astar_moves",
    "available_bench_planners",
    "base_planner",
    "is_anytime",
    "resolve_planners",
    "variant",
]

#: The grid A* in both move modes; the 8-move optimum is the reference cost (it contains the 4-move steps).
ASTAR_PLANNERS = tuple(f"{ASTAR}-{moves}" for moves in _core.MOVE_COUNTS)

#: The A*'s own memory budget in the benchmarks (MB); the machine has 24 GiB.
ASTAR_MAX_MEMORY_MB = 8192.0

#: Every OMPL planner mccd knows of; a build has them all or, without OMPL, none.
KNOWN_OMPL = tuple(OMPL_PREFIX + name for name in _core.OmplPlanner)

#: Variants (module docstring): after the planner's name and ``+``.
VARIANT_SEPARATOR = "+"
REFINE = "refine"
SIMPLIFY = "simplify"
UNIFORM = _core.OmplSampler.UNIFORM.value

#: The refinement rows: the 8-move A* plan refined, and simplified by OMPL.
ASTAR_VARIANTS = tuple(f"{ASTAR}-8{VARIANT_SEPARATOR}{v}" for v in (REFINE, SIMPLIFY))

#: OMPL PathSimplifier's time on the A* plan in ``astar-8+simplify`` (s).
SIMPLIFY_BUDGET_S = 1.0


def base_planner(planner: str) -> str:
    """The planner without its variant: ``astar-8+refine`` -> ``astar-8``."""
    return planner.split(VARIANT_SEPARATOR, 1)[0]


def variant(planner: str) -> str | None:
    """The variant of a benchmark name (``refine``, ``simplify``, ``uniform``), None without one."""
    parts = planner.split(VARIANT_SEPARATOR, 1)
    return parts[1] if len(parts) == 2 else None


def _uniform(ompl: str) -> str:
    return f"{ompl}{VARIANT_SEPARATOR}{UNIFORM}"


#: Every name some build accepts (a build without OMPL lacks the OMPL ones).
_KNOWN_NAMES = frozenset((*ASTAR_PLANNERS, *ASTAR_VARIANTS, *KNOWN_OMPL, *map(_uniform, KNOWN_OMPL)))


def available_bench_planners() -> list[str]:
    """Every planner of "all" in this build: the A*, its refinement rows, then OMPL's."""
    # Through the module, so that tests can stand in a build without OMPL.
    ompl = [name for name in planning.available_planners() if name.startswith(OMPL_PREFIX)]
    # The simplify baseline needs OMPL's PathSimplifier.
    variants = [v for v in ASTAR_VARIANTS if ompl or variant(v) != SIMPLIFY]
    return [*ASTAR_PLANNERS, *variants, *ompl]


def _named_planners() -> list[str]:
    """Every name this build accepts: "all"'s and the OMPL planners with the uniform sampler."""
    available = available_bench_planners()
    return available + [_uniform(name) for name in available if name.startswith(OMPL_PREFIX)]


def is_anytime(planner: str) -> bool:
    """True for OMPL planners whose sampling does not depend on the budget (read at smaller budgets)."""
    base = base_planner(planner)
    return base in KNOWN_OMPL and _core.is_anytime(base[len(OMPL_PREFIX) :])


def astar_moves(planner: str) -> int | None:
    """8 or 4 for an A* benchmark name (with or without a variant), None otherwise."""
    base = base_planner(planner)
    return int(base.split("-")[1]) if base in ASTAR_PLANNERS else None


def resolve_planners(names: Iterable[str] | str | None) -> list[str]:
    """The benchmark planners for a list of names ("all" or None: every available one; "astar": both
    move modes), without duplicates, in the given order.

    Raises ``InvalidInputError`` for an unknown name and ``NotAvailableError`` for an OMPL planner
    this build does not have (both name the value and list the available planners).
    """
    if names is None or names == "all":
        names = ["all"]
    elif isinstance(names, str):
        names = [n.strip() for n in names.split(",") if n.strip()]
    available = available_bench_planners()
    named = _named_planners()
    resolved: list[str] = []
    for name in names:
        if name == "all":
            expanded = available
        elif name == ASTAR:
            expanded = list(ASTAR_PLANNERS)
        elif name in named:
            expanded = [name]
        elif name in _KNOWN_NAMES:
            raise _core.NotAvailableError(
                f"planner '{name}' is not available in this build (available: {', '.join(available)})",
                field="planners",
            )
        else:
            raise _core.InvalidInputError(
                f"unknown planner '{name}' (available: all, astar, {', '.join(available)}; "
                f"ompl-<name>{VARIANT_SEPARATOR}{UNIFORM} for the uniform sampler)",
                ErrorCode.UNKNOWN_NAME,
                field="planners",
            )
        resolved += [p for p in expanded if p not in resolved]
    if not resolved:
        raise _core.InvalidInputError(
            "no planner given (available: all, astar, " + ", ".join(available) + ")",
            ErrorCode.BAD_SHAPE,
            field="planners",
        )
    return resolved
