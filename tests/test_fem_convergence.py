"""FE natural frequencies converge to exact ones at the O(h^4) rate of cubic Hermite elements."""

from dataclasses import replace

import numpy as np
import pytest

from piezobeam.errors import PiezobeamError, SolverError
from piezobeam.fem import allocate, build_mesh, fe_modes
from piezobeam.fem import modes as fem_modes
from piezobeam.modal import exact_modes
from piezobeam.system import Beam, PiezoBeam, default_system

LENGTH, WIDTH, THICK, RHO, E = 0.5, 0.02, 0.002, 7800.0, 2.0e11
EI = E * WIDTH * THICK**3 / 12
RHO_A = RHO * WIDTH * THICK
BETA_L = {
    ("clamped", "free"): [1.875104069, 4.694091133, 7.854757438],
    ("clamped", "clamped"): [4.730040745, 7.853204624, 10.99560784],
    ("pinned", "pinned"): [np.pi, 2 * np.pi, 3 * np.pi],
}


def uniform(left, right, **kw):
    return PiezoBeam(Beam(LENGTH, WIDTH, THICK, RHO, E, left, right), **kw)


def exact_hz(beta_l):
    return np.asarray(beta_l) ** 2 * np.sqrt(EI / (RHO_A * LENGTH**4)) / (2 * np.pi)


def slope(h, err):
    return np.polyfit(np.log(h), np.log(err), 1)[0]


@pytest.mark.parametrize("bcs", list(BETA_L))
def test_uniform_beam_frequencies_converge_at_fourth_order(bcs):
    system = uniform(*bcs)
    counts = np.array([8, 16, 32])
    ref = exact_hz(BETA_L[bcs])
    err = np.array([np.abs(fe_modes(system, count=3, elements=n).frequencies_hz - ref) / ref for n in counts])
    for k in range(3):
        rate = slope(1.0 / counts, err[:, k])
        assert 3.85 < rate < 4.15, (bcs, k, rate)
    assert np.all(err[-1] < 1e-5)


def test_free_free_beam_has_two_rigid_modes_then_the_clamped_clamped_values():
    system = uniform("free", "free", allow_rigid_modes=True)
    modes = fe_modes(system, count=4, elements=64)
    assert np.all(modes.frequencies_hz[:2] == 0.0)
    np.testing.assert_allclose(modes.frequencies_hz[2:], exact_hz(BETA_L[("clamped", "clamped")][:2]), rtol=5e-7)
    assert "rigid" in modes.message


def patched(left, right):
    s = default_system()
    allow = left == right == "free"
    return replace(s, beam=replace(s.beam, left=left, right=right), allow_rigid_modes=allow)


def scaled_mesh_modes(system, k, count=3):
    return fe_modes(_model(system, k), count=count).frequencies_hz


def _model(system, k):
    from piezobeam.fem import FEModel

    return FEModel(system, build_mesh(system, patch_elements=3 * k, other_elements=10 * k))


@pytest.mark.parametrize("bcs", [("clamped", "free"), ("clamped", "clamped"), ("pinned", "pinned"),
                                 ("free", "free"), ("sliding", "pinned")])
def test_patched_beam_frequencies_converge_at_fourth_order(bcs):
    """Meshes (5, 3, 5) k for k = 1, 2, 4, 8: successive differences shrink by 2^p, p ~ 4.

    """
    system = patched(*bcs)
    rigid = 2 if bcs == ("free", "free") else 0
    f = np.array([scaled_mesh_modes(system, k, 3 + rigid) for k in (1, 2, 4, 8)])[:, rigid:]
    d = np.abs(np.diff(f, axis=0))
    rate = np.log2(d[:-1] / d[1:])
    assert np.all((3.7 < rate) & (rate < 4.3)), (bcs, rate)
    if rigid:
        assert np.all(scaled_mesh_modes(system, 1, 2) == 0.0)


def test_paper_mesh_first_frequency_is_converged_to_a_few_ppm():
    system = default_system()
    f1, f2 = scaled_mesh_modes(system, 1), scaled_mesh_modes(system, 2)
    extrapolated = (16 * f2 - f1) / 15
    assert abs(f1[0] / extrapolated[0] - 1) < 1e-6
    assert abs(f1[2] / extrapolated[2] - 1) < 2e-4


def test_patched_beam_against_exact_modes():
    system = default_system()
    exact = exact_modes(system, 3).frequencies_hz
    errors = np.array([scaled_mesh_modes(system, k) / exact - 1 for k in (1, 2, 4, 8, 16)])
    rates = np.log2(errors[:-1] / errors[1:])
    assert np.all((3.9 < rates) & (rates < 4.1)), rates
    assert np.all(np.abs(errors[-1]) < 2e-9)


@pytest.mark.parametrize("elements", [5000, 20000])
def test_fine_meshes_keep_the_frequencies_to_round_off(elements):
    """K's condition grows like (l/h)^4 (a plain shift-invert lost f1 entirely at 10 000
    elements); the discretisation error is below 1e-14 here, so what remains is round-off."""
    system = default_system()
    exact = exact_modes(system, 3).frequencies_hz
    modes = fe_modes(system, count=3, elements=elements)
    assert abs(modes.frequencies_hz[0] / 15.5774848 - 1) < 1e-8
    np.testing.assert_allclose(modes.frequencies_hz, exact, rtol=1e-8)
    assert np.all(modes.residuals < 1e-6) and "eigen-residuals" in modes.message


@pytest.mark.parametrize("bcs", list(BETA_L) + [("free", "free")])
def test_uniform_beams_on_fine_meshes_match_the_closed_form(bcs):
    rigid = 2 if bcs == ("free", "free") else 0
    system = uniform(*bcs, allow_rigid_modes=bool(rigid))
    modes = fe_modes(system, count=3 + rigid, elements=20000)
    beta_l = BETA_L[("clamped", "clamped") if rigid else bcs]
    assert np.all(modes.frequencies_hz[:rigid] == 0.0)
    np.testing.assert_allclose(modes.frequencies_hz[rigid:], exact_hz(beta_l), rtol=1e-8)


def test_meshes_beyond_the_supported_fineness_are_refused():
    system = default_system()
    with pytest.raises(PiezobeamError, match="mesh too fine"):
        fe_modes(system, count=1, elements=fem_modes.MAX_ELEMENTS + 1)
    with pytest.raises(PiezobeamError, match="mesh too fine"):
        fe_modes(system, count=1, size=0.9 * system.beam.length / fem_modes.MAX_ELEMENTS)


def test_an_inaccurate_eigensolver_is_an_error_not_a_number(monkeypatch):
    """Shift-invert through a factorisation of K - sigma M itself loses digits like
    eps (l/h)^4: at 5000 elements f1 is off by 1e-6 (15.6126 Hz at 10 000).  The relative
    eigen-residual, taken with the square-root factorisation, refuses that result."""
    import scipy.sparse.linalg as sla

    def direct(model, inverse, count):
        return sla.eigsh(model.stiffness.tocsc(), k=count, M=model.mass.tocsc(), sigma=inverse.sigma,
                         which="LM")

    monkeypatch.setattr(fem_modes, "_solve", direct)
    with pytest.raises(SolverError, match="eigen-residual"):
        fe_modes(default_system(), count=1, elements=5000)
    coarse = fe_modes(default_system(), count=1, elements=500)  # few digits lost: accepted
    assert coarse.residuals[0] < fem_modes.RESIDUAL_TOL
    assert abs(coarse.frequencies_hz[0] / exact_modes(default_system(), 1).frequencies_hz[0] - 1) < 1e-8


def test_paper_mesh_and_element_allocation():
    system = default_system()
    mesh = build_mesh(system)
    assert mesh.counts == (5, 3, 5) and mesh.n_elements == 13
    np.testing.assert_allclose(mesh.nodes[[5, 8]], [0.165, 0.235])
    assert build_mesh(system, elements=1000).counts == (413, 175, 412)
    assert sum(build_mesh(system, elements=7).counts) == 7
    assert build_mesh(system, size=0.01).counts == (17, 7, 17)
    assert allocate([1.0, 0.001], 3) == [2, 1]
    with pytest.raises(PiezobeamError, match="cannot mesh 3 segments"):
        build_mesh(system, elements=2)
    with pytest.raises(PiezobeamError, match="size must be positive"):
        build_mesh(system, size=-1.0)


def test_mode_shapes_are_mass_orthonormal_and_interpolate_smoothly():
    modes = fe_modes(default_system(), count=3, elements=60)
    m = modes.model
    np.testing.assert_allclose(modes.vectors.T @ (m.mass @ modes.vectors), np.eye(3), atol=1e-10)
    x = np.linspace(0, 0.4, 2001)
    phi, dphi = modes.shapes(x), modes.shapes(x, 1)
    np.testing.assert_allclose(phi[:, 0], 0.0, atol=1e-14)
    np.testing.assert_allclose(dphi[:, 0], 0.0, atol=1e-14)
    # the slope is the derivative of the deflection (C1 interpolation)
    np.testing.assert_allclose(np.gradient(phi, x, axis=1)[:, 1:-1], dphi[:, 1:-1], atol=2e-3 * np.abs(dphi).max())
    assert np.all(modes.shapes([0.4])[:, 0] != 0)


SUPPORTS = ("clamped", "free", "pinned", "sliding")


@pytest.mark.parametrize("left", SUPPORTS)
@pytest.mark.parametrize("right", SUPPORTS)
def test_mesh_supports_are_the_modal_boundary_objects(left, right):
    """The removed DOFs and the rigid-mode count follow the modal solver's supports."""
    from piezobeam.fem import rigid_mode_count
    from piezobeam.modal.boundary import BOUNDARY

    system = replace(default_system(), beam=replace(default_system().beam, left=left, right=right),
                     allow_rigid_modes=True)
    mesh = build_mesh(system)
    assert mesh.left is BOUNDARY[left] and mesh.right is BOUNDARY[right]
    removed = sorted(set(range(mesh.n_dofs)) - set(mesh.free_dofs))
    expected = [d for d in (0, 1) if BOUNDARY[left].fixed[d]]
    expected += [mesh.n_dofs - 2 + d for d in (0, 1) if BOUNDARY[right].fixed[d]]
    assert removed == expected
    assert (rigid_mode_count(system) > 0) == system.beam.has_rigid_modes
