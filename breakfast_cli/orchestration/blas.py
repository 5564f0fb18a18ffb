"""One BLAS thread and one BLAS kernel in every worker process (base/numerics.py says why).

Every worker already is one of N parallel processes on N cores; a multi-threaded BLAS inside each
only oversubscribes them (two OpenBLAS threads ran slower than one on a 2-core machine, issue 9),
and a kernel of the CPU's own choosing makes a seed's figures depend on the machine (issue 28).
Where numpy is already loaded (a Dask worker started without its nanny imports it first)
threadpoolctl, when installed, limits the running pools instead.  This module must not import numpy.
"""

from __future__ import annotations

from breakfast_cli.base import numerics

BLAS_ENV = dict(numerics.THREADS)  # the thread variables a worker runs with


def worker_env() -> dict:
    """The variables a worker process is started with: the pins of base/numerics (the user's own
    values under BREAKFAST_NUMERICS=native)."""
    env = numerics.pinned_env()
    return {k: env[k] for k in numerics.PINNED_VARIABLES if k in env}


def pin_blas_threads() -> None:
    """Pin this process's BLAS (idempotent; call before importing numpy)."""
    numerics.pin()


def thread_settings(_task=None) -> dict:
    """What this process's BLAS runs with (for tests and benches): env, and the live pools
    when threadpoolctl is installed.  Takes (and ignores) a task, so an engine can run it."""
    doc = numerics.status()
    doc["numerics_env"] = doc["env"]
    doc["env"] = {k: doc["env"][k] for k in BLAS_ENV}
    return doc
