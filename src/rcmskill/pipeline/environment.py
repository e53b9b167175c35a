"""The process's setup, done explicitly by the app and the notebooks (never on import)."""

from __future__ import annotations

import os

__all__ = ["quiet_kernels", "single_threaded"]

_LIMITS = []


def single_threaded() -> None:
    """One BLAS and OpenMP thread for every library loaded so far (and scipy's, loaded here).

    A matrix product's rounding depends on how many threads share it: the same config gives the
    same numbers in the app's kernels, in ``python -m rcmskill.run`` and in JupyterLab, and two
    notebooks running at once do not oversubscribe the cores.
    """
    import scipy.linalg  # noqa: F401  (loads SciPy's OpenBLAS, so that the limit covers it)
    from threadpoolctl import threadpool_limits

    _LIMITS.append(threadpool_limits(limits=1))


def quiet_kernels(verbose: bool, code_version: str) -> None:
    """What the app's kernels inherit: one BLAS thread each, the code's version, quiet unless
    ``verbose``."""
    for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ[var] = "1"
    os.environ["RCMSKILL_CODE_VERSION"] = code_version
    os.environ["RCMSKILL_VERBOSE"] = "1" if verbose else "0"
    os.environ.setdefault("PYDEVD_DISABLE_FILE_VALIDATION", "1")
    os.environ.setdefault("JUPYTER_PLATFORM_DIRS", "1")
