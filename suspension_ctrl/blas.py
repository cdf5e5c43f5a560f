"""One BLAS thread for the exact engines.

The engines multiply many small matrices (a few states, a few hundred samples); a
multi-threaded BLAS spends longer starting its threads than computing such products,
and on a busy machine much longer. :func:`single_thread` limits BLAS to one thread for
the duration of a block (the setting is restored afterwards); parallel sweeps use
processes or a cluster instead (:mod:`suspension_ctrl.sweep`).
"""

from __future__ import annotations

import sys
from collections.abc import Iterator
from contextlib import contextmanager

_CONTROLLER = None
_SEEN_SCIPY = False


@contextmanager
def single_thread() -> Iterator[None]:
    """Run the block with one BLAS thread (numpy's, and SciPy's once it is loaded)."""
    global _CONTROLLER, _SEEN_SCIPY
    scipy_loaded = "scipy.linalg" in sys.modules
    if _CONTROLLER is None or (scipy_loaded and not _SEEN_SCIPY):
        from threadpoolctl import ThreadpoolController

        _CONTROLLER = ThreadpoolController()
        _SEEN_SCIPY = scipy_loaded
    with _CONTROLLER.limit(limits=1, user_api="blas"):
        yield
