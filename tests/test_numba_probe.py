"""roughnav._numba: numba's first compilation does not load scipy.linalg (0.2 s of a short
command), and scipy.linalg and numba's BLAS functions still work afterwards."""

from __future__ import annotations

import subprocess
import sys

SCRIPT = """
import sys
import numpy as np
from roughnav.roughsets import DecisionTable, greedy_reduct
t = DecisionTable.from_arrays(np.array([[0, 1], [1, 1], [1, 0]]), np.array([0, 1, 1]))
greedy_reduct(t)
print("scipy.linalg" in sys.modules)
import numba
import scipy.linalg
@numba.njit
def dot(a, b):
    return np.dot(a, b)
print(dot(np.ones(3), np.arange(3.0)), scipy.linalg.det(np.eye(2)))
"""


def test_the_blas_probe_is_skipped_and_blas_still_works() -> None:
    res = subprocess.run([sys.executable, "-c", SCRIPT], capture_output=True, text=True,
                         check=True, timeout=300)
    assert res.stdout.split() == ["False", "3.0", "1.0"], res.stderr
