"""numba for roughnav's kernels, without the SciPy import of its first compilation.

numba's first compilation (or cache load) in a process imports ``numba.np.arraymath``, which
imports ``scipy.linalg`` only to decide whether its ``np.correlate`` and ``np.convolve`` may call
BLAS: 0.2 s of a one-second ``roughnav reduce``. No roughnav kernel uses those two, so here that
one import runs with ``scipy.linalg`` kept from loading, and numba takes its own loop for them.
Afterwards scipy.linalg imports as usual, and numba's ``np.dot`` and ``np.linalg`` look for BLAS
again when they are compiled. Kernel modules import numba from here.
"""

from __future__ import annotations

import importlib.abc
import importlib.machinery
import sys
from collections.abc import Sequence
from types import ModuleType

import numba

from roughnav import cachedirs

__all__ = ["numba"]


class _WithoutLinalg(importlib.abc.MetaPathFinder):
    def find_spec(self, fullname: str, path: Sequence[str] | None = None,
                  target: ModuleType | None = None) -> importlib.machinery.ModuleSpec | None:
        if fullname == "scipy.linalg":
            raise ModuleNotFoundError("scipy.linalg is not loaded for numba's BLAS probe",
                                      name=fullname)
        return None


if cachedirs.CACHE_OFF:
    # no folder can take numba's cache: compile roughnav's cache=True kernels without one
    # (numba would refuse them: "cannot cache function ...: no locator available")
    from numba.core.dispatcher import Dispatcher

    # (a method replaced on purpose, see above)
    Dispatcher.enable_caching = lambda self: None  # type: ignore[method-assign]

if "numba.np.arraymath" not in sys.modules and "scipy.linalg" not in sys.modules:
    _finder = _WithoutLinalg()
    sys.meta_path.insert(0, _finder)
    try:
        import numba.np.arraymath
    finally:
        sys.meta_path.remove(_finder)
