"""BLAS threads of the project's own processes (nodes, the ``fatigue-dhm`` tools).

Every matrix here is small (≤ 84 × 84, the LQP's KKT system) and the node graph runs six
processes on few cores, so BLAS threads only add synchronisation and contend with the
other processes: measured on 2 cores, the six-process graph ran 5–10 % faster and used
10 % less CPU per step single-threaded (bench/bench_graph.py with and without
OPENBLAS_NUM_THREADS=1). A value the user set is kept.
"""

import os

BLAS_THREAD_VARIABLES = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS")


def single_threaded_blas() -> None:
    """Default the BLAS thread variables to 1 (inherited by child processes). Takes effect
    only before numpy is first imported, so entry points call it first."""
    for name in BLAS_THREAD_VARIABLES:
        os.environ.setdefault(name, "1")
