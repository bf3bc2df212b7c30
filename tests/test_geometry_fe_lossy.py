"""A lossy system with non-linear geometry on the finite elements: the terms of
piezobeam.mhb.models.fem_terms sum on one base model (docs/geometry.md), and the lossy
stretching FE meets the lossy stretching Ritz model as modes and elements converge."""

from dataclasses import replace

import numpy as np
import pytest
import scipy.linalg
from numpy.polynomial import Polynomial
from test_fem_damping import amplitude, newton
from test_geometry import _clamped_clamped_paper

from piezobeam.fem import FEModel
from piezobeam.fem.hermite import curvature_matrix, gauss_rule
from piezobeam.geometry import material_linear, with_geometry
from piezobeam.geometry.fe import StretchingTerm, fe_stretching_model
from piezobeam.geometry.fe_inextensible import InextensibleTerm, fe_inextensible_model
from piezobeam.mhb.fourier import fourier_basis
from piezobeam.mhb.models import fem_model, ritz_model
from piezobeam.mhb.models.fem_damping import MaterialDampingTerm
from piezobeam.modal import exact_modes
from piezobeam.rom import reduced_model
from piezobeam.system import default_system, segments

X_MID = 0.2


def with_loss(system, z2=9e11, z3=3e10):
    mat = replace(system.material("PIC151"), strain_damping_2=z2, rate_damping_3=z3)
    return system.with_materials(mat)


def dense(model, values):
    """Values on ``model.pattern``, shape (N, nnz), as (N, n, n)."""
    out = np.zeros((len(values), model.n, model.n))
    rows, cols = model.pattern
    out[:, rows, cols] = values
    return out


@pytest.mark.parametrize("build, kind, system", [
    (fe_stretching_model, StretchingTerm, _clamped_clamped_paper("stretching", "top")),
    (fe_inextensible_model, InextensibleTerm, with_geometry(material_linear(default_system()), "inextensible")),
])
def test_a_lossy_geometric_model_is_the_sum_of_its_terms(build, kind, system):
    """Force, Jacobians and voltage derivative of the composed model are those of the loss-free
    geometric model plus the damping term alone; the conservative part leaves the loss out."""
    lossy = build(with_loss(system), point=X_MID, elements=8)
    plain = build(system, point=X_MID, elements=8)
    assert [type(t) for t in lossy.terms] == [MaterialDampingTerm, kind]
    assert lossy.rates == max(1, kind.rates) and len(lossy.pattern[0]) == lossy.n ** 2
    np.testing.assert_array_equal(lossy.stiffness.toarray(), plain.stiffness.toarray())
    loss = lossy.term(MaterialDampingTerm)
    rng = np.random.default_rng(5)
    q = 1e-3 * rng.normal(size=(3, lossy.n))
    v, a, u = 300 * q * rng.normal(size=q.shape), 1e5 * q * rng.normal(size=q.shape), np.array([0.0, 40.0, -80.0])
    a_ = a if lossy.rates == 2 else None
    f = lossy.force(q, u, v, a_)
    np.testing.assert_allclose(f, plain.force(q, u, v, a) + loss.force(q, u, v), rtol=1e-12,
                               atol=1e-12 * np.abs(f).max())
    np.testing.assert_allclose(lossy.conservative_force(q, u, v, a_), plain.force(q, u, v, a), rtol=1e-12,
                               atol=1e-12 * np.abs(f).max())
    np.testing.assert_allclose(lossy.force_voltage(q, u, v, a_), plain.force_voltage(q, u, v, a), rtol=1e-12,
                               atol=1e-12 * np.abs(lossy.force_voltage(q, u, v, a_)).max())
    jq, jv, _ = loss.jacobians(q, u, v)
    base = lossy.base
    scatter = np.zeros((3, lossy.n, lossy.n))
    scatter[:, base.pattern[0], base.pattern[1]] = jq
    plain_jq = plain.force_jacobian(q, u, v, a) if plain.rates else plain.force_jacobian(q, u)
    np.testing.assert_allclose(dense(lossy, lossy.force_jacobian(q, u, v, a_)), dense(plain, plain_jq) + scatter,
                               rtol=1e-12, atol=1e-12 * np.abs(scatter).max())
    rate_v = lossy.force_rate_jacobian(q, u, v, a_)[0]
    scatter[:, base.pattern[0], base.pattern[1]] = jv
    expected = scatter + (dense(plain, plain.force_rate_jacobian(q, u, v, a)[0]) if plain.rates else 0.0)
    np.testing.assert_allclose(dense(lossy, rate_v), expected, rtol=1e-12, atol=1e-12 * np.abs(expected).max())


def test_lossy_stretching_fe_against_the_lossy_stretching_ritz_model():
    """The clamped-clamped beam with the paper's patch pair (material law linear), both losses,
    100 V at the first linear natural frequency (95.74 Hz), three harmonics: the FE amplitude at
    mid-span (0.43897 mm) is mesh-converged (13 -> 26 elements: 1e-4, 26 -> 52: 6e-6); the Ritz
    amplitude falls towards it as exact shape functions are added (3.2 %, 1.75 %, 0.50 % above
    with 1, 3 and 9; 0.52 % with 12: the modes lack the curvature jump of the actuation moment
    at the patch edges, where the rate-cubic loss sits, and off the phase resonance that error
    falls only about as 1/n; the next test closes it with the missing shape).  Neither term is
    small: without the loss the amplitude is 46 % larger, without the stretching 7 %."""
    plain = _clamped_clamped_paper("stretching", "both")
    system = with_loss(plain)
    one = ritz_model(reduced_model(system, modes=(0,)), point=X_MID)
    omega = float(np.sqrt(scipy.linalg.eigh(one.stiffness, one.mass, eigvals_only=True)[0]))
    voltage = 100.0
    coarse, fine = (amplitude(*newton(fe_stretching_model(system, point=X_MID, elements=e), omega, voltage))
                    for e in (13, 26))
    assert coarse == pytest.approx(fine, rel=3e-4)
    errors = np.array([amplitude(*newton(ritz_model(reduced_model(system, modes=tuple(range(k))), point=X_MID),
                                         omega, voltage)) / fine - 1 for k in (1, 3, 9)])
    assert np.all(np.diff(errors) < 0) and 0 < errors[-1] < 8e-3
    assert errors[0] > 3 * errors[-1]
    lossless = amplitude(*newton(fe_stretching_model(plain, point=X_MID, elements=13), omega, voltage))
    linear = amplitude(*newton(ritz_model(reduced_model(with_geometry(system, "linear"), modes=tuple(range(9))),
                                          point=X_MID), omega, voltage))
    assert lossless > 1.4 * fine and linear > 1.05 * fine


def test_the_command_line_takes_a_lossy_stretching_file_with_fem(tmp_path, capsys):
    """``piezobeam response FILE --fem`` builds the FE model under the file's beam theory
    (piezobeam.geometry.fe_models): the continued state at 100 V is the library's balance of
    the same lossy stretching FE model (6 elements)."""
    import json

    from piezobeam.cli.main import main
    from piezobeam.system.files import dumps

    system = with_loss(_clamped_clamped_paper("stretching", "both"))
    path = tmp_path / "lossy-stretching.toml"
    path.write_text(dumps(system), encoding="utf-8")
    one = ritz_model(reduced_model(system, modes=(0,)), point=X_MID)
    omega = float(np.sqrt(scipy.linalg.eigh(one.stiffness, one.mass, eigvals_only=True)[0]))
    code = main(["response", str(path), "--fem", "--elements", "6", "--voltage", "100",
                 "--frequency", repr(omega / (2 * np.pi)), "--point", "0.2", "--harmonics", "3", "--json"])
    out = capsys.readouterr()
    assert code == 0, out.err
    record = json.loads(out.out)
    assert record["model_description"] == "finite elements (6 elements, 10 DOFs)"
    expected = amplitude(*newton(fe_stretching_model(system, point=X_MID, elements=6), omega, 100.0))
    assert record["points"][0]["amplitude_m"][0] == pytest.approx(expected, rel=1e-7)


def static_voltage_shape(system):
    """The clamped-clamped beam's static deflection under 1 V, as [(x0, x1, (w, w', w''))] per
    segment (numpy Polynomials).  Unloaded, the moment m_10 w'' + m_01 is linear in x, so
    w'' = (c0 + c1 x - m_01) / m_10 on every segment, integrated from w = w' = 0 at x = 0, with
    c0, c1 making w and w' vanish at x = l.  Its curvature jumps at a patch edge by the
    actuation moment over EI, which no sum of exact modes does (their EI Phi'' is continuous)."""
    segs = segments(system)

    def pieces(c0, c1):
        out, slope, disp = [], 0.0, 0.0
        for s in segs:
            (m01, m10) = s.section.moment_law[0, 1], s.section.moment_law[1, 0]
            curvature = Polynomial([(c0 - m01) / m10, c1 / m10])
            d1 = curvature.integ(lbnd=s.x0) + slope
            d0 = d1.integ(lbnd=s.x0) + disp
            out.append((s.x0, s.x1, (d0, d1, curvature)))
            slope, disp = d1(s.x1), d0(s.x1)
        return out, np.array([slope, disp])

    _, free = pieces(0.0, 0.0)
    columns = np.array([pieces(1.0, 0.0)[1] - free, pieces(0.0, 1.0)[1] - free]).T
    return pieces(*np.linalg.solve(columns, -free))[0]


class WithShape:
    """The exact modes of ``system`` and one more shape function after them (``pieces`` as
    :func:`static_voltage_shape` returns them, scaled to a peak of 1): a Ritz basis for
    ``reduced_model(..., modal=)``."""

    def __init__(self, system, count, pieces):
        self.modes = exact_modes(system, count)
        self.pieces = pieces
        self.n_rigid = self.modes.n_rigid
        self.omega = np.append(self.modes.omega, self.modes.omega[-1])
        self.scale = 1.0 / max(np.abs(w(np.linspace(x0, x1, 33))).max() for x0, x1, (w, _, _) in pieces)

    def shapes(self, x, derivative=0):
        x = np.atleast_1d(np.asarray(x, dtype=float))
        extra = np.zeros_like(x)
        for i, (x0, x1, poly) in enumerate(self.pieces):
            inside = (x >= x0) & ((x < x1) | (i == len(self.pieces) - 1))
            extra[inside] = poly[derivative](x[inside])
        return np.vstack([self.modes.shapes(x, derivative), self.scale * extra])


def volume_loss(system, points, weights, kappa, rate, dt):
    """The energy the damping stress T_d = zeta_2 S^2 S' + zeta_3 S'^3 dissipates in a cycle,
    sum over samples dt * int_V T_d S' dV, with the bending strain S = -(z - z_n) kappa: Gauss
    in x (``points``, ``weights``) and four Gauss points across each layer (``kappa``, ``rate``:
    curvature and its rate, shape (N, len(points)))."""
    g, w = np.polynomial.legendre.leggauss(4)
    total = 0.0
    for s in segments(system):
        on = (points >= s.x0) & (points < s.x1)
        zn = s.section.neutral_axis
        for layer in s.section.layers:
            mat = layer.material
            half, mid = 0.5 * layer.thickness, 0.5 * (layer.z_bottom + layer.z_top) - zn
            z = mid + half * g
            S = -z[None, None, :] * kappa[:, on, None]
            Sd = -z[None, None, :] * rate[:, on, None]
            density = (mat.strain_damping_2 * S**2 + mat.rate_damping_3 * Sd**2) * Sd**2
            total += layer.width * half * np.einsum("tqz,z,q->", density, w, weights[on])
    return total * dt


def cycle_energies(model, balance, x, omega, voltage, samples=64):
    """(q, v, voltage work, Rayleigh loss) of the balance's orbit over one cycle (J)."""
    basis = fourier_basis(balance.harmonics, samples)
    X = balance.coefficients(x)
    q, v = basis.synthesis @ X, omega * (basis.synthesis @ basis.derivative @ X)
    u = voltage * basis.cos_tau
    dt = 2 * np.pi / omega / samples
    voltage_force = model.force(q, u, v) - model.force(q, 0 * u, v)
    D = model.damping.toarray() if hasattr(model.damping, "toarray") else np.asarray(model.damping)
    return q, v, -np.sum(voltage_force * v) * dt, np.einsum("ti,ij,tj->", v, D, v) * dt


@pytest.mark.parametrize("geometry, detuning, side", [("stretching", 1.0, 1), ("linear", 0.98, 1),
                                                     ("linear", 1.02, -1)])
def test_the_lossy_ritz_gap_is_the_missing_patch_edge_shape(geometry, detuning, side):
    """The lossy clamped-clamped case of the test above, 100 V at Omega_0 under stretching and
    2 % either side of it on the linear beam.  Energy per cycle: on the FE orbit (26 elements),
    the 3-mode Ritz orbit and the Ritz orbit with the static voltage deflection as a fourth
    shape, the voltage's work equals the Rayleigh loss plus the volume integral of T_d S' (S the
    bending strain, as both models' damping law takes it; eight Gauss points per element against
    the FE's three, the Ritz tensor C3 not used): both models integrate their damping exactly.
    The modes alone miss the FE amplitude by 0.9 % to 2.6 %, above it when the fundamental lags
    its forcing by less than 90 degrees and below when by more (the sign of the first-order
    error of the edge-concentrated zeta_3 loss); with the static shape, whose curvature jumps at
    the patch edges as the actuation moment makes it, the same three modes meet the FE to 4e-4:
    the gap is the basis's, not the FE's (docs/geometry.md)."""
    system = with_loss(_clamped_clamped_paper(geometry, "both"))
    one = ritz_model(reduced_model(system, modes=(0,)), point=X_MID)
    omega = detuning * float(np.sqrt(scipy.linalg.eigh(one.stiffness, one.mass, eigvals_only=True)[0]))
    voltage, modes = 100.0, (0, 2, 4)
    fe = (fe_stretching_model(system, point=X_MID, elements=26) if geometry == "stretching"
          else fem_model(FEModel.from_system(system, elements=26), point=X_MID))
    mesh = fe.fe_model.mesh
    xi, wg = gauss_rule(8)
    h = mesh.lengths[:, None]
    points = (mesh.nodes[:-1, None] + xi * h).ravel()
    weights = (wg * h).ravel()
    B = curvature_matrix(xi[None, :], h)
    dt = 2 * np.pi / omega / 64

    balance, x = newton(fe, omega, voltage)
    reference = amplitude(balance, x)
    q, v, work, rayleigh = cycle_energies(fe, balance, x, omega, voltage)
    on_mesh = [np.einsum("egi,tei->teg", B, fe.fe_model.assembler.gather(r)).reshape(len(r), -1) for r in (q, v)]
    loss = volume_loss(system, points, weights, *on_mesh, dt)
    assert loss > 3 * rayleigh                         # the non-linear loss dominates
    assert work == pytest.approx(rayleigh + loss, rel=1e-8)

    basis = WithShape(system, max(modes) + 1, static_voltage_shape(system))
    gaps = []
    for idx in (modes, modes + (max(modes) + 1,)):
        model = ritz_model(reduced_model(system, modes=idx, modal=basis), point=X_MID)
        balance, x = newton(model, omega, voltage)
        q, v, work, rayleigh = cycle_energies(model, balance, x, omega, voltage)
        curvature = basis.shapes(points, 2)[list(idx)]
        loss = volume_loss(system, points, weights, q @ curvature, v @ curvature, dt)
        assert work == pytest.approx(rayleigh + loss, rel=1e-8)
        gaps.append(amplitude(balance, x) / reference - 1)
    assert side * gaps[0] > 8e-3 and abs(gaps[1]) < 5e-4
