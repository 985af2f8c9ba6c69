"""Numerical plumbing shared by the design studies: BLAS threads and JSON-safe numbers."""

import math

import numpy as np
from threadpoolctl import threadpool_limits

__all__ = ["single_threaded_blas", "jsonable"]


def single_threaded_blas():
    """Context manager that runs BLAS/LAPACK on one thread (threadpoolctl).

    The studies solve many small eigenproblems (up to ~200 x 200); at that size a
    threaded BLAS gains nothing and only adds contention between threads.

    Returns
    -------
    threadpoolctl.threadpool_limits
        The limit, active until the ``with`` block ends.
    """
    return threadpool_limits(limits=1, user_api="blas")


def jsonable(x):
    """``x`` in plain JSON types, for the ``--json`` output of the ``quad-design`` studies.

    Parameters
    ----------
    x : object
        Nested dicts, lists, tuples and arrays of numbers (numpy or Python), strings,
        bools and None.

    Returns
    -------
    object
        The same structure of dicts (string keys), lists and Python scalars; non-finite
        floats become the strings ``'inf'`` / ``'-inf'``, NaN becomes None.
    """
    if isinstance(x, dict):
        return {str(k): jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple, np.ndarray)):
        return [jsonable(v) for v in x]
    if hasattr(x, "item"):
        x = x.item()
    if isinstance(x, float) and not math.isfinite(x):
        return None if math.isnan(x) else ("inf" if x > 0 else "-inf")
    return x
