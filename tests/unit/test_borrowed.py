"""raildyn.simulation.borrowed: an ownerless view is the same memory (writes reach the
array), keeps shape and strides, and anything else passes through. (That it counts no
reference is measured, not tested: numba's counts are not visible from Python.)"""

import numba
import numpy as np

from raildyn.simulation.borrowed import borrowed


@numba.njit
def _write_through(a, value):
    v = borrowed(a)
    v[1, 2] = value
    return v.shape[0], v.shape[1], v.strides[0], v[0, 0]


@numba.njit
def _scalar(x):
    return borrowed(x) + 1.0


def test_a_borrowed_view_is_the_same_memory():
    a = np.arange(12.0).reshape(3, 4)
    rows, cols, stride, first = _write_through(a, -7.0)
    assert (rows, cols, stride, first) == (3, 4, a.strides[0], 0.0)
    assert a[1, 2] == -7.0
    assert _scalar(2.5) == 3.5
