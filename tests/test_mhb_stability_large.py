"""Stability of large models (Hill's matrix above the dense limit) against the full Hill spectrum.

Paths of the paper's FE mesh get their exponents from the eigenvalues nearest zero, the sign
of det dR/dx and the exponents carried along the path (mhb.hill, mhb._assemble.Observer);
every point's verdict must be the one of the full spectrum (all 2 n (2H+1) eigenvalues), also
through the strain-localising stretch at 100 V where two fast real exponents (up to 1e5 rad/s,
far outside the computed disk) make the states unstable without changing the sign of det.
"""

import math

import numpy as np
import pytest

from piezobeam.fem import FEModel
from piezobeam.mhb import Balance, PolynomialModel, frequency_response, hill
from piezobeam.mhb.hill import GROWTH_TOLERANCE, floquet_exponents
from piezobeam.mhb.models import fem_model
from piezobeam.system import default_system


def _full_verdicts(model, path, indices=None):
    b = Balance(model, path.harmonics)
    stable = []
    for i in range(path.size) if indices is None else indices:
        omega = 2 * math.pi * path.frequency_hz[i]
        x = path.coefficients[i].ravel()
        exps = floquet_exponents(b, b.jacobian(x, omega=omega, voltage=path.voltage_v[i]), omega=omega,
                                 dense_limit=10**9)
        stable.append(not np.any(exps.real > GROWTH_TOLERANCE * omega))
    return np.array(stable)


@pytest.mark.slow
def test_fe_path_through_the_localising_stretch_flags_the_points_full_hill_flags():
    model = fem_model(FEModel.from_system(default_system()), point=0.37)
    path = frequency_response(model, voltage=100.0, band_hz=(15.3, 15.7), harmonics=3, tolerance=1e-8,
                              max_steps=150)
    assert 2 * Balance(model, 3).size > hill.DENSE_LIMIT           # the partial route is the one taken
    # every point next to a change of the verdict, and every third point (the full spectrum of this
    # 364 x 364 pencil is the slow part)
    change = np.flatnonzero(path.stable[1:] != path.stable[:-1])
    checked = np.unique(np.concatenate([change, change + 1, np.arange(0, path.size, 3)]))
    full = _full_verdicts(model, path, checked)
    assert (~full).sum() > 5 and full.sum() > 5 and change.size >= 1
    np.testing.assert_array_equal(path.stable[checked], full)
    # some states are unstable by fast real exponents far outside the computed disk |lambda| < Omega
    omega = 2 * math.pi * path.frequency_hz
    fast = np.nanmax(path.exponents.real, axis=1) > 10 * omega
    assert fast.any() and not path.stable[fast].any()


def test_partial_route_flags_the_points_full_hill_flags_on_a_duffing_chain(monkeypatch):
    """Three coupled Duffing oscillators with the dense limit forced to zero: the partial route
    (nearest eigenvalues, det sign, carried exponents) against the full spectrum at every point."""
    k = np.array([[2.0, -1.0, 0.0], [-1.0, 2.0, -1.0], [0.0, -1.0, 1.5]])
    model = PolynomialModel(np.eye(3), 0.02 * np.eye(3) + 0.01 * k, k,
                            [(j, 0.3, [3 if i == j else 0 for i in range(3)]) for j in range(3)],
                            [(0, 0.05, [0, 0, 0])])
    band = (0.35 / (2 * math.pi), 0.8 / (2 * math.pi))
    reference = frequency_response(model, voltage=1.0, band_hz=band, harmonics=5, bifurcations=False)
    monkeypatch.setattr(hill, "DENSE_LIMIT", 0)
    path = frequency_response(model, voltage=1.0, band_hz=band, harmonics=5, bifurcations=False)
    assert path.size == reference.size and (~path.stable).any()
    np.testing.assert_array_equal(path.stable, reference.stable)
    np.testing.assert_array_equal(path.stable, _full_verdicts(model, path))
