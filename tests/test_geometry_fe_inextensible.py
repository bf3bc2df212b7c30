"""The inextensible beam on the finite elements (piezobeam.geometry.fe_inextensible) against the
literature's cantilever coefficients, the Ritz model of the same energies and its own mesh
convergence (docs/geometry.md)."""

import numpy as np
import pytest

from piezobeam.errors import ConfigError
from piezobeam.geometry import material_linear, with_geometry
from piezobeam.geometry.fe_inextensible import InextensibleTerm, fe_inextensible_model
from piezobeam.mhb import backbone
from piezobeam.mhb.models import ritz_model
from piezobeam.rom import reduced_model
from piezobeam.system import Beam, PiezoBeam, default_system

UNIT = dict(length=1.0, width=1.0, thickness=1.0, density=1.0, youngs_modulus=12.0)
# Single-mode backbone coefficients c = 3 K3 / (8 omega0^2) - N / 4 of the uniform cantilever's
# mass-normalised modes 1 and 2 from the tabulated K3, N (Anderson, Nayfeh & Balachandran 1996;
# the values of tests/test_geometry.py): omega = omega0 (1 + c a^2), a the modal amplitude.
LITERATURE = {0: 3 * 40.44 / (8 * 1.875104069 ** 4) - 4.597 / 4,
              1: 3 * 13418.0 / (8 * 4.694091133 ** 4) - 144.7 / 4}


def _unit_cantilever():
    return PiezoBeam(Beam(**UNIT, left="clamped", right="free", geometry="inextensible"))


def _coefficient(model, mode, tip):
    """(f / f0 - 1) / a^2 on the backbone at tip amplitude ``tip`` (a = tip / 2: |Phi(l)| = 2)."""
    path = backbone(model, mode=mode, amplitude_max=tip, harmonics=3)
    assert path.success
    f = np.interp(tip, path.amplitude_m, path.frequency_hz)
    return (f / path.frequency_hz[0] - 1) / (tip / 2) ** 2


def _geometric_force(model, q, u, v, a):
    return model.term(InextensibleTerm).force(q, u, v, a)


@pytest.fixture(scope="module")
def patched():
    return fe_inextensible_model(default_system(), point=0.37, elements=24)


def test_jacobians_are_exact(patched):
    """The geometric force is cubic in (q, u) and quadratic in v, linear in a: central
    differences of its geometric part are exact up to the cubic's h^2 term."""
    m = patched
    rng = np.random.default_rng(4)
    q = rng.normal(size=(3, m.n)) * 1e-3
    v, a, u = q * 60 * rng.normal(size=q.shape), q * 4e3 * rng.normal(size=q.shape), np.array([20.0, -60.0, 90.0])
    jq = m.force_jacobian(q, u, v, a).reshape(3, m.n, m.n)
    jv, ja = (j.reshape(3, m.n, m.n) for j in m.force_rate_jacobian(q, u, v, a))
    base = np.zeros_like(jq)
    rows, cols = m.base.pattern
    base[:, rows, cols] = m.base.force_jacobian(q, u)
    for which, x, jac in (("q", q, jq - base), ("v", v, jv), ("a", a, ja)):
        h = 1e-4 * np.abs(x).max()
        for j in range(0, m.n, 5):
            args = {"q": q, "v": v, "a": a}
            up, down = dict(args), dict(args)
            step = np.zeros_like(x)
            step[:, j] = h
            up[which], down[which] = x + step, x - step
            fd = (_geometric_force(m, up["q"], u, up["v"], up["a"])
                  - _geometric_force(m, down["q"], u, down["v"], down["a"])) / (2 * h)
            err = np.abs(jac[:, :, j] - fd).max() / np.abs(jac).max()
            assert err < 1e-7, (which, j, err)
    fd_u = 0.5 * (m.force(q, u + 1, v, a) - m.force(q, u - 1, v, a))
    assert np.allclose(m.force_voltage(q, u, v, a), fd_u, rtol=1e-9, atol=1e-12 * np.abs(fd_u).max())


def test_generalised_forces_are_the_ritz_forces_through_the_interpolation(patched):
    """The paper's set-up (patches, voltage): the Ritz field w = Phi p put on the mesh
    (q = T p, T the least-squares Hermite fit of the exact shape functions) gives Ritz forces
    T^T f_FE(T p, u, T p', T p'') -- every term, curvature, voltage and inertia, evaluated by
    the FE code's own pointwise quadrature instead of the Ritz tensors."""
    m = patched
    system = with_geometry(default_system(), "inextensible")
    rom = reduced_model(system, modes=(0, 1, 2))
    linear = ritz_model(reduced_model(with_geometry(default_system(), "linear"), modes=(0, 1, 2)), point=0.37)
    ritz = ritz_model(rom, point=0.37)
    from piezobeam.fem import FEModel
    fe = FEModel.from_system(with_geometry(default_system(), "linear"), elements=24)
    x = np.linspace(0.0, system.beam.length, 4001)
    t = np.linalg.lstsq(fe.interpolation(x, 0), rom.shape_values(x, 0).T, rcond=None)[0]      # (n_fe, 3)
    rng = np.random.default_rng(7)
    p = rng.normal(size=(4, 3)) * 3e-3 / np.abs(ritz.output)
    pv, pa = p * 300 * rng.normal(size=p.shape), p * 2e5 * rng.normal(size=p.shape)
    u = np.array([0.0, 50.0, -100.0, 200.0])
    expected = ritz.force(p, u, pv, pa) - linear.force(p, u)
    got = _geometric_force(m, p @ t.T, u, pv @ t.T, pa @ t.T) @ t
    assert np.abs(expected).max() > 0
    assert np.allclose(got, expected, rtol=2e-4, atol=2e-4 * np.abs(expected).max())


@pytest.mark.slow
def test_uniform_cantilever_backbones_against_the_literature_and_mesh_convergence():
    """Modes 1 (hardening) and 2 (softening) of the uniform cantilever: the FE backbone's
    coefficient, extrapolated to zero amplitude from tip amplitudes 0.01 and 0.02 l, is the
    literature's; at 0.02 l its error against five exact shape functions (Ritz) falls like
    h^4 (Hermite elements) from 4 to 8 elements."""
    system = _unit_cantilever()
    ritz = ritz_model(reduced_model(system, modes=range(5)), point=1.0)
    meshes = {e: fe_inextensible_model(system, point=1.0, elements=e) for e in (4, 8)}
    for mode, c in LITERATURE.items():
        small, large = (_coefficient(meshes[8], mode, tip) for tip in (0.01, 0.02))
        assert (4 * small - large) / 3 == pytest.approx(c, rel=2e-3)
        errors = np.abs(np.array([_coefficient(meshes[4], mode, 0.02), large]) - _coefficient(ritz, mode, 0.02))
        assert np.log2(errors[0] / errors[1]) > 3.3, errors
        assert errors[1] < 1e-3 * abs(c)


@pytest.mark.slow
def test_patched_cantilever_backbones_ritz_against_fe():
    """The paper's set-up, geometry alone (material law linear): mode 1 at 8 mm and mode 2 at
    1 mm at x = 370 mm.  Five exact shape functions and the FE mesh give the same linear
    frequency and frequency shift; the FE shift converges with the mesh."""
    system = with_geometry(material_linear(default_system()), "inextensible")
    ritz = ritz_model(reduced_model(system, modes=range(5)), point=0.37)
    for mode, amplitude in ((0, 8e-3), (1, 1e-3)):
        paths = [backbone(m, mode=mode, amplitude_max=amplitude, harmonics=3)
                 for m in (ritz, *(fe_inextensible_model(system, point=0.37, elements=e) for e in (8, 16)))]
        assert all(p.success for p in paths)
        shifts = [p.frequency_hz[-1] / p.frequency_hz[0] - 1 for p in paths]
        assert paths[2].frequency_hz[0] == pytest.approx(paths[0].frequency_hz[0], rel=1e-5)
        assert shifts[2] == pytest.approx(shifts[0], rel=5e-5)
        assert abs(shifts[2] - shifts[0]) < abs(shifts[1] - shifts[0])
        assert abs(shifts[0]) > 5e-6                     # not a rounding: 8e-4 % and -5.8e-3 %


def test_needs_an_axially_free_end():
    with pytest.raises(ConfigError, match="beam.geometry"):
        fe_inextensible_model(PiezoBeam(Beam(**UNIT, left="clamped", right="clamped")), point=0.5)
