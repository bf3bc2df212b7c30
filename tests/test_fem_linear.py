"""Linear FE responses against closed forms and the exact solution of the segmented beam."""

import numpy as np
import pytest

from piezobeam.errors import PiezobeamError
from piezobeam.fem import FEModel, build_mesh, harmonic_response, static_response
from piezobeam.system import Beam, PiezoBeam, default_system, segments


def test_load_vector_is_a_pair_of_moments_at_the_patch_ends():
    model = FEModel.from_system(default_system())
    gamma0 = segments(default_system())[1].section.moment_law[0, 1]
    load = model.load
    nonzero = np.flatnonzero(load)
    # slope DOFs of the nodes at x1 = 165 mm and x2 = 235 mm (free DOFs start at node 1)
    assert list(model.mesh.nodes[(model.mesh.free_dofs[nonzero]) // 2]) == pytest.approx([0.165, 0.235])
    np.testing.assert_allclose(load[nonzero], [gamma0, -gamma0], rtol=1e-14)


def test_static_tip_deflection_of_the_cantilever_equals_the_curvature_jump_closed_form():
    """M = EI kappa + Gamma0 U = 0 everywhere: kappa = -Gamma0 U / EI in the patch, 0 elsewhere."""
    system = default_system()
    patch = segments(system)[1]
    kappa = -patch.section.moment_law[0, 1] * 100.0 / patch.section.EI
    l, x1, x2 = system.beam.length, patch.x0, patch.x1
    x = np.array([0.1, 0.2, 0.3, 0.37, 0.4])
    inside = np.clip(x, x1, x2)
    # w(x) = int_0^x kappa(s) (x - s) ds
    exact = kappa * ((x - x1) ** 2 - (x - inside) ** 2) / 2
    for mesh in ({}, {"elements": 40}):
        model = FEModel.from_system(system, **mesh)
        w = model.interpolation(x) @ static_response(model, 100.0)
        np.testing.assert_allclose(w, exact, rtol=1e-8, atol=1e-10 * np.abs(exact).max())
    assert exact[-1] == pytest.approx(kappa * ((l - x1) ** 2 - (l - x2) ** 2) / 2)


def test_static_response_refuses_rigid_body_supports():
    free = PiezoBeam(Beam(0.4, 0.02, 0.002, 7800, 2e11, "free", "free"), allow_rigid_modes=True)
    with pytest.raises(PiezobeamError, match="rigid-body"):
        static_response(FEModel.from_system(free, elements=4))


def exact_harmonic(system, omega, x, voltage=1.0):
    """w(x) of the damped segmented beam under U = voltage cos(omega t), complex amplitude.

    Per segment (1 + i omega beta) EI w'''' = (omega^2 - i omega alpha) rho_A w; the total
    moment (1 + i omega beta) EI w'' + Gamma0 U and the shear force are continuous.
    """
    segs = segments(system)
    d = system.damping
    n = len(segs)
    rows, rhs = [], []
    lam = [((omega**2 - 1j * omega * d.alpha) * s.section.rho_A
            / ((1 + 1j * omega * d.beta) * s.section.EI)) ** 0.25 for s in segs]

    def basis(i, s, k):
        """k-th derivative of (sin, cos, sinh, cosh)(lam s)."""
        L = lam[i]
        trig = [np.sin, np.cos, np.sinh, np.cosh]
        sign = [[1, 1, 1, 1], [1, -1, 1, 1], [-1, -1, 1, 1], [-1, 1, 1, 1]]
        order = [[0, 1, 2, 3], [1, 0, 3, 2], [0, 1, 2, 3], [1, 0, 3, 2]]
        return np.array([sign[k][j] * trig[order[k][j]](L * s) for j in range(4)]) * L**k

    def row(i, s, k, factor=1.0):
        r = np.zeros(4 * n, complex)
        r[4 * i: 4 * i + 4] = factor * basis(i, s, k)
        return r

    def stiff(i):
        return (1 + 1j * omega * d.beta) * segs[i].section.EI

    def end(bc, i, s):
        return {"clamped": (0, 1), "pinned": (0, 2), "sliding": (1, 3), "free": (2, 3)}[bc]

    for k in end(system.beam.left, 0, 0.0):
        rows.append(row(0, 0.0, k))
        rhs.append(0.0)
    for i in range(n - 1):
        h = segs[i].length
        for k in (0, 1):
            rows.append(row(i, h, k) - row(i + 1, 0.0, k))
            rhs.append(0.0)
        g = [segs[j].section.moment_law[0, 1] * voltage for j in (i, i + 1)]
        rows.append(row(i, h, 2, stiff(i)) - row(i + 1, 0.0, 2, stiff(i + 1)))
        rhs.append(g[1] - g[0])
        rows.append(row(i, h, 3, stiff(i)) - row(i + 1, 0.0, 3, stiff(i + 1)))
        rhs.append(0.0)
    for k in end(system.beam.right, n - 1, segs[-1].length):
        rows.append(row(n - 1, segs[-1].length, k))
        rhs.append(0.0)
    c = np.linalg.solve(np.array(rows), np.array(rhs, complex))
    i = np.clip(np.searchsorted([s.x1 for s in segs], x), 0, n - 1)
    return np.array([c[4 * j: 4 * j + 4] @ basis(j, xx - segs[j].x0, 0) for j, xx in zip(i, x)])


@pytest.mark.parametrize("frequency", [15.4, 80.0])
def test_linear_harmonic_response_converges_to_the_exact_segmented_beam(frequency):
    system = default_system()
    omega = 2 * np.pi * frequency
    x = np.array([0.1, 0.2, 0.37, 0.4])
    exact = exact_harmonic(system, omega, x)
    errors = []
    for k in (1, 2, 4):
        model = FEModel(system, build_mesh(system, patch_elements=3 * k, other_elements=10 * k))
        w = model.interpolation(x) @ harmonic_response(model, omega=omega)
        errors.append(np.max(np.abs(w - exact)) / np.max(np.abs(exact)))
    # O(h^4); finer meshes soon meet the round-off floor, which grows like eps (l / h)^4
    assert np.log2(errors[0] / errors[1]) > 3.8, errors
    assert errors[-1] < 3e-7


def test_exact_reference_reproduces_the_static_limit():
    system = default_system()
    model = FEModel.from_system(system)
    x = np.array([0.2, 0.4])
    static = model.interpolation(x) @ static_response(model)
    np.testing.assert_allclose(exact_harmonic(system, 1e-3, x).real, static, rtol=1e-6)
