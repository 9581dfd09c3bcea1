"""Kernel facts: unit integral, zero first moment, derivative consistency."""
import numpy as np
import pytest
from scipy.integrate import quad

from fluid_isph.kernels import dw, w


@pytest.mark.parametrize("kernel", ["cubic", "wendland"])
def test_kernel_integral_is_one(kernel):
    h = 0.37
    val, _ = quad(lambda r: 2 * np.pi * r * w(np.array([r]), h, kernel)[0], 0, 2 * h, points=[h], epsabs=1e-13)
    assert abs(val - 1.0) < 1e-10


def _lattice(h, ratio):
    dr = h / ratio
    n = int(2 * ratio) + 2
    i = np.arange(-n, n + 1) * dr
    X, Y = np.meshgrid(i, i)
    return X, Y, dr


@pytest.mark.parametrize("kernel", ["cubic", "wendland"])
def test_lattice_normalisation_and_first_moment(kernel):
    h = 1.0
    X, Y, dr = _lattice(h, 10.0)
    r = np.hypot(X, Y)
    W = w(r, h, kernel)
    assert abs((W * dr * dr).sum() - 1.0) < 1e-6
    assert abs((W * X * dr * dr).sum()) < 1e-12
    assert abs((W * Y * dr * dr).sum()) < 1e-12


def test_lattice_normalisation_converges_with_resolution():
    h = 1.0
    errs = []
    for ratio in (2.0, 4.0, 8.0):
        X, Y, dr = _lattice(h, ratio)
        errs.append(abs((w(np.hypot(X, Y), h, "cubic") * dr * dr).sum() - 1.0))
    assert errs[0] > errs[1] > errs[2]
    assert errs[2] < 1e-6


@pytest.mark.parametrize("kernel", ["cubic", "wendland"])
def test_derivative_matches_finite_difference(kernel):
    h = 0.5
    r = np.linspace(0.01, 0.99, 97)
    eps = 1e-6
    fd = (w(r + eps, h, kernel) - w(r - eps, h, kernel)) / (2 * eps)
    assert np.allclose(dw(r, h, kernel), fd, rtol=0, atol=1e-6 * np.abs(fd).max())
    assert np.all(w(np.array([2 * h, 3 * h]), h, kernel) == 0.0)


def _reference(q, h, kernel):
    """(W, dW/dr) of the textbook piecewise definitions, one branch per piece (the compiled
    kernels evaluate both pieces and select one)."""
    if q >= 2.0:
        return 0.0, 0.0
    if kernel == "cubic":
        s = 10.0 / (7.0 * np.pi) / (h * h)
        if q < 1.0:
            return s * (1.0 - 1.5 * q * q + 0.75 * q * q * q), s / h * (-3.0 * q + 2.25 * q * q)
        return s * 0.25 * (2.0 - q) ** 3, -0.75 * s / h * (2.0 - q) ** 2
    s = 7.0 / (4.0 * np.pi) / (h * h)
    t = 1.0 - 0.5 * q
    return s * t**4 * (2.0 * q + 1.0), -5.0 * s / h * q * t**3


@pytest.mark.parametrize("kernel", ["cubic", "wendland"])
def test_pieces_selected_at_their_joints(kernel):
    """Values on both sides of the joint q = 1 and of the support's end q = 2, exactly at them
    and beyond, are the piecewise definition's: a select that took the wrong piece near a
    joint, or let the cubic's (2 - q)^3 through past q = 2, would differ there."""
    h = 0.0104
    one, two = np.nextafter(1.0, 0.0), np.nextafter(2.0, 0.0)
    q = np.array([0.0, 0.3, one, 1.0, np.nextafter(1.0, 2.0), 1.7, two, 2.0, np.nextafter(2.0, 3.0), 2.3, 3.0])
    r = q * h
    ref = np.array([_reference(qi, h, kernel) for qi in r / h])
    assert np.allclose(w(r, h, kernel), ref[:, 0], rtol=1e-13, atol=0.0)
    assert np.allclose(dw(r, h, kernel), ref[:, 1], rtol=1e-13, atol=0.0)
    assert np.all(w(r[r / h >= 2.0], h, kernel) == 0.0) and np.all(dw(r[r / h >= 2.0], h, kernel) == 0.0)


@pytest.mark.parametrize("kernel", ["cubic", "wendland"])
def test_nan_distance_stays_nan(kernel):
    """A NaN position must not be read as 'outside the support' (zero): the solver's blow-up
    check relies on NaN reaching the pressure."""
    assert np.isnan(w(np.array([np.nan]), 0.01, kernel)[0])
    assert np.isnan(dw(np.array([np.nan]), 0.01, kernel)[0])
