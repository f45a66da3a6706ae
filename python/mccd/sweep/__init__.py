"""Parameter sweeps on Dask distributed (``mccd sweep``): a sweep file's points, run one Dask task
each on single-threaded worker processes, their rows stored as they arrive, and a summary.

`run_sweep` runs a sweep file; `load_sweep` validates one. docs/studies.md explains the format.
"""

from mccd.sweep.engine import SweepOutcome, run_sweep
from mccd.sweep.spec import SweepError, SweepSpec, load_sweep

__all__ = ["SweepError", "SweepOutcome", "SweepSpec", "load_sweep", "run_sweep"]
