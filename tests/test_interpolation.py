"""The cell and node searches of the interpolation against NumPy's, on uniform and stretched axes.

The searches first take the cell a uniform spacing would give and keep it when it holds the
point; the answer must be the binary search's on every axis, to the index (the weights then
follow to the bit): points at the nodes themselves, off the axis, and NaN included.
"""
import numpy as np
import pytest

from dumpflow.coupling.interpolation import _cell_of, axis_weights, face_and_centre_weights, uniform_scale

AXES = {
    "uniform": np.linspace(-0.45, 0.45, 91),
    "uniform, rounded": -0.45 + 0.01 * np.arange(91),
    "stretched": np.cumsum(np.r_[0.0, 0.002 * 1.15 ** np.arange(30)]),
    "two cells": np.array([0.0, 0.1, 1.0]),
}


def _points(f, rng):
    span = f[-1] - f[0]
    return np.r_[f, 0.5 * (f[1:] + f[:-1]), f[0] - 0.1 * span, f[-1] + 0.1 * span,
                 rng.uniform(f[0] - 0.05 * span, f[-1] + 0.05 * span, 2000), np.nextafter(f, np.inf),
                 np.nextafter(f, -np.inf)]


@pytest.mark.parametrize("axis", AXES)
def test_the_cell_of_a_point_is_the_binary_searchs(axis):
    f = AXES[axis]
    rng = np.random.default_rng(3)
    for x in _points(f, rng):
        want = min(max(int(np.searchsorted(f, x, side="right")) - 1, 0), len(f) - 2)
        assert _cell_of(f, x, uniform_scale(f)) == want, x


@pytest.mark.parametrize("axis", AXES)
def test_node_weights_are_those_of_numpys_search(axis):
    c = AXES[axis]
    rng = np.random.default_rng(4)
    for x in _points(c, rng):
        i0, i1, w = axis_weights(c, x)
        if x <= c[0]:
            assert (i0, i1, w) == (0, 0, 0.0)
        elif x >= c[-1]:
            assert (i0, i1, w) == (len(c) - 1, len(c) - 1, 0.0)
        else:
            i = int(np.searchsorted(c, x)) - 1
            assert (i0, i1) == (i, i + 1), x
            assert w == (x - c[i]) / (c[i + 1] - c[i])
            assert 0.0 <= w <= 1.0


def test_a_nan_point_gets_a_cell_of_the_grid():
    # int(NaN) is undefined in the compiled guess: the range test must send it to the search
    for f in AXES.values():
        assert 0 <= _cell_of(f, np.nan, uniform_scale(f)) <= len(f) - 2


@pytest.mark.parametrize("axis", AXES)
def test_face_and_centre_weights_interpolate_a_linear_field_exactly(axis):
    f = AXES[axis]
    c = 0.5 * (f[1:] + f[:-1])
    rng = np.random.default_rng(5)
    for x in rng.uniform(c[0], c[-1], 500):
        i0, i1, wi, j0, j1, wj = face_and_centre_weights(f, c, x, uniform_scale(f))
        assert f[i0] <= x <= f[i1] and c[j0] <= x <= c[j1]
        assert (1 - wi) * f[i0] + wi * f[i1] == pytest.approx(x, abs=1e-15)
        assert (1 - wj) * c[j0] + wj * c[j1] == pytest.approx(x, abs=1e-15)
