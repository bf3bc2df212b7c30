"""Checks of the identification tests' stand-ins (conftest.py): the textbook cantilever modes
and the independent single-harmonic solver, which must satisfy the balance equations it was
derived from and agree with piezobeam.hb."""

import numpy as np

from piezobeam.hb import SingleModeOscillator, harmonic_balance
from piezobeam.system import default_system


def test_cantilever_modes_are_mass_normalised_and_clamped(cantilever_modes):
    modes = cantilever_modes(default_system(), 3)
    x = np.linspace(0, modes.length, 20001)
    phi = modes.shapes(x)
    gram = modes.rho_a * np.trapezoid(phi[:, None, :] * phi[None, :, :], x, axis=-1)
    assert np.allclose(gram, np.eye(3), atol=1e-6)
    assert np.allclose(modes.shapes(0.0)[:, 0], 0.0, atol=1e-12)
    assert np.allclose(modes.shapes(modes.length, 2)[:, 0], 0.0, atol=1e-6 * modes.k**2)


def _balance_residuals(co, w, u, A):
    """Both first-harmonic balance equations (conftest docstring) at (A, phi), phi taken from
    their ratio: zero at a steady state.  Relative to the size of their terms."""
    X = A * A
    K = co.c - co.m * w * w + 0.75 * co.eps1 * X
    Pf, Qf = u * (co.f + 0.75 * co.g * X), u * (co.f + 0.25 * co.g * X)
    phi = np.arctan2(co.d * w * A / Qf, K * A / Pf)
    cos_eq = K * A - Pf * np.cos(phi)
    sin_eq = co.d * w * A - Qf * np.sin(phi)
    scale = np.abs(K * A) + np.abs(Pf) + co.d * w * A + np.abs(Qf)
    return np.abs(cos_eq) / scale, np.abs(sin_eq) / scale


def test_duffing_solver_satisfies_the_balance_and_agrees_with_hb(standin_solver):
    co = SingleModeOscillator(m=1.0, d=0.02, c=1.0, eps1=-0.1, f=1.0, g=0.2)
    omega, voltage = np.array([0.97, 1.0, 1.2]), np.array([0.02, 0.01, 0.01])
    amp, stable = standin_solver(co, omega=omega, voltage=voltage)
    assert np.isfinite(amp[0]).sum() == 3 and stable[0].sum() == 2
    # the balance its name promises: every reported amplitude solves both equations
    for w, u, row in zip(omega, voltage, amp):
        A = row[np.isfinite(row)]
        assert A.size > 0
        for r in _balance_residuals(co, w, u, A):
            assert np.all(r < 1e-10)
    # and a wrong amplitude does not
    assert max(r.max() for r in _balance_residuals(co, omega[0], voltage[0], 1.01 * amp[0, :3])) > 1e-4
    states = harmonic_balance(co, omega=omega, voltage=voltage)
    assert np.allclose(states.modal_amplitude, amp, rtol=1e-8, equal_nan=True)
    assert np.array_equal(states.stable, stable)
