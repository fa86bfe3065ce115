"""BLAS threads for the surface work: one.

This module owns one decision.  The linear algebra of the response surfaces is tiny (tens of
columns), and a multi-threaded OpenBLAS spends far longer starting and synchronising its
threads than computing.  On a shared 2-core machine it made every L-BFGS-B call of the
trade-off sweep about 6 times slower: 15.9 s against 2.4 s for 5 weights, measured.  The
analyses therefore run their surface work with BLAS on one thread; the parallelism of a study
comes from the batch's processes instead.
"""

from __future__ import annotations

import contextlib


@contextlib.contextmanager
def single_threaded_blas():
    """BLAS on one thread inside the block (also usable as a decorator)."""
    from threadpoolctl import threadpool_limits

    with threadpool_limits(limits=1, user_api="blas"):
        yield
