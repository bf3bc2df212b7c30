"""A lossy system with non-linear geometry on the finite elements: the terms of
piezobeam.mhb.models.fem_terms sum on one base model (docs/geometry.md), and the lossy
stretching FE meets the lossy stretching Ritz model as modes and elements converge."""

from dataclasses import replace

import numpy as np
import pytest
import scipy.linalg
from test_fem_damping import amplitude, newton
from test_geometry import _clamped_clamped_paper

from piezobeam.geometry import material_linear, with_geometry
from piezobeam.geometry.fe import StretchingTerm, fe_stretching_model
from piezobeam.geometry.fe_inextensible import InextensibleTerm, fe_inextensible_model
from piezobeam.mhb.models import ritz_model
from piezobeam.mhb.models.fem_damping import MaterialDampingTerm
from piezobeam.rom import reduced_model
from piezobeam.system import default_system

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
    with 1, 3 and 9; 0.52 % with 12: the rate-cubic loss under stretching converges slowly in the
    Ritz basis).  Neither term is small: without the loss the amplitude is 46 % larger, without
    the stretching 7 %."""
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
