"""The section law against an independent symbolic integration of the enthalpy (8)."""

from dataclasses import replace

import numpy as np
import pytest
import sympy as sp

from piezobeam.system import (
    Beam,
    Damping,
    Material,
    Patch,
    PiezoBeam,
    default_system,
    paper_to_consistent,
    section_at,
    segments,
)

PIC = Material("P", 7790.0, 6.67e10, -2.1e-10, 3.1e9, -1.4e18, -3.7e-8, -0.036, 2.1e-8)


def symbolic_law(hb, hc, b, Eb, mat, faces):
    """H_L(kappa, U) of a beam with a patch on ``faces``, integrated from (8) with sympy.

    The layers, the field signs (E_z = +U/h_c on top, -U/h_c at the bottom) and the neutral
    axis are set up here from the geometry alone, independently of piezobeam.system.
    """
    k, U, z, zn = sp.symbols("kappa U z z_n", real=True)
    hb, hc, b = (sp.nsimplify(v) for v in (hb, hc, b))
    E0, E1, E2 = (sp.nsimplify(v) for v in (mat.youngs_modulus, mat.youngs_modulus_1, mat.youngs_modulus_2))
    g0, g1, g2, nu0 = (sp.nsimplify(v) for v in (mat.gamma0, mat.gamma1, mat.gamma2, mat.nu0))
    layers = [(-hb / 2, hb / 2, sp.nsimplify(Eb), 0)]
    if faces in ("top", "both"):
        layers.append((hb / 2, hb / 2 + hc, E0, 1))
    if faces in ("bottom", "both"):
        layers.append((-hb / 2 - hc, -hb / 2, E0, -1))
    axial = sum(E * b * sp.integrate(z - zn, (z, z0, z1)) for z0, z1, E, _ in layers)
    zn_value = sp.solve(axial, zn)[0]
    total = 0
    for z0, z1, E, s in layers:
        S = -(z - zn_value) * k
        if s == 0:
            H = E * S**2 / 2
        else:
            Ez = s * U / hc
            H = (E0 * S**2 / 2 + E1 * S**3 / 3 + E2 * S**4 / 4 - g0 * S * Ez - g1 * S**2 * Ez / 2
                 - g2 * S**3 * Ez / 3 - nu0 * Ez**2 / 2)
        total += b * sp.integrate(sp.expand(H), (z, z0, z1))
    poly = sp.Poly(sp.expand(total), k, U)
    a = np.zeros((5, 3))
    for (i, j), c in poly.terms():
        a[i, j] = float(c)
    return a, float(zn_value)


def one_sided(faces="top", shift=0.0):
    beam = Beam(0.4, 0.025, 0.003, 7800.0, 2.089e11)
    patches = [Patch(0.165, 0.07, 0.001, "P", faces)]
    if shift:
        patches = [Patch(0.165, 0.07, 0.001, "P", "top"), Patch(0.165 + shift, 0.07, 0.0005, "P", "bottom")]
    return PiezoBeam(beam, tuple(patches), (PIC,), Damping())


@pytest.mark.parametrize("faces", ["top", "bottom", "both"])
def test_law_matches_symbolic_integration(faces):
    sec = section_at(one_sided(faces), 0.2)
    ref, zn = symbolic_law(0.003, 0.001, 0.025, 2.089e11, PIC, faces)
    assert sec.neutral_axis == pytest.approx(zn, rel=1e-12, abs=1e-15)
    np.testing.assert_allclose(sec.law, ref, rtol=1e-9, atol=1e-12 * np.abs(ref[np.nonzero(ref)]).min())


def test_neutral_axis_makes_axial_force_vanish():
    sec = section_at(one_sided("top"), 0.2)
    zn = sec.neutral_axis
    assert zn > 0
    force = sum(l.material.youngs_modulus * l.moment_of_area(1, zn) for l in sec.layers)
    assert abs(force) < 1e-12 * sec.EI


def test_symmetric_section_has_no_even_terms_and_paper_coefficients():
    sec = section_at(default_system().with_convention("consistent"), 0.2)
    m = sec.moment_law
    assert sec.neutral_axis == 0.0
    assert m[2, 0] == 0 and m[1, 1] == 0  # E1 and gamma1 terms cancel (section 7)
    b, hb, hc = 0.025, 0.003, 0.001
    mat = default_system().material("PIC151")
    a1 = mat.youngs_modulus * b / 6 * ((hb / 2 + hc) ** 3 - (hb / 2) ** 3)
    a3 = mat.youngs_modulus_2 * b / 20 * ((hb / 2 + hc) ** 5 - (hb / 2) ** 5)
    b1 = mat.gamma0 * b / 2 * ((hb / 2 + hc) ** 2 - (hb / 2) ** 2)
    b3 = mat.gamma2 * b / 12 * ((hb / 2 + hc) ** 4 - (hb / 2) ** 4)
    EbIb = 2.089e11 * b * hb**3 / 12
    assert sec.EI == pytest.approx(EbIb + 4 * a1, rel=1e-13)  # composite, not EbIb + 2 a1 of eq. (21)
    assert m[3, 0] == pytest.approx(8 * a3, rel=1e-13)  # eq. (25): 8 a3 = 2/5 E2 b [...]
    assert m[0, 1] == pytest.approx(2 * b1 / hc, rel=1e-13)
    assert m[2, 1] == pytest.approx(6 * b3 / hc, rel=1e-13)


def test_paper_convention_doubles_quartic_and_flips_gamma2():
    s = default_system()
    cons = section_at(s.with_convention("consistent"), 0.2).moment_law
    pap = section_at(s.with_convention("paper"), 0.2).moment_law
    assert pap[3, 0] == pytest.approx(2 * cons[3, 0])
    assert pap[2, 1] == pytest.approx(-cons[2, 1])
    assert pap[1, 0] == cons[1, 0] and pap[0, 1] == cons[0, 1]


@pytest.mark.parametrize("system", [default_system(), one_sided("top"), one_sided(shift=0.02)],
                         ids=["symmetric", "one-sided", "shifted"])
def test_conversion_maps_paper_onto_consistent_exactly(system):
    converted = system.with_convention("consistent").with_materials(
        *(paper_to_consistent(m) for m in system.materials))
    for a, b in zip(segments(system.with_convention("paper")), segments(converted)):
        np.testing.assert_allclose(a.section.moment_law, b.section.moment_law, rtol=1e-12, atol=1e-300)


def test_converted_table2_value():
    m = paper_to_consistent(default_system().material("PIC151"))
    assert m.youngs_modulus_2 == pytest.approx(-2.8e18)
    assert m.d31_2 == pytest.approx(0.0227, abs=5e-5)


def test_shifted_patches_give_quadratic_terms():
    segs = segments(one_sided(shift=0.02))
    assert len(segs) == 5
    overlap_free = [s for s in segs if len(s.section.layers) == 2]
    assert all(s.section.moment_law[2, 0] != 0 for s in overlap_free)


def test_enthalpy_derivatives_consistent():
    h = PIC.enthalpy()
    S, E, d = 3e-4, 2e4, 1e-9
    assert h.stress(S, E) == pytest.approx((h(S + d, E) - h(S - d, E)) / (2 * d), rel=1e-6)
    dE = 1e-2
    assert h.displacement(S, E) == pytest.approx(-(h(S, E + dE) - h(S, E - dE)) / (2 * dE), rel=1e-6)
    # eq. (12) with S^3 in its last term
    g0, g1, g2 = PIC.gamma0, PIC.gamma1, PIC.gamma2
    assert h.displacement(S, E) == pytest.approx(g0 * S + g1 * S**2 / 2 + g2 * S**3 / 3 + PIC.nu0 * E)


def _tangent_zero_on_a_grid(section, voltage, strains):
    """Smallest strain on a fine grid where dM/dkappa (at +U or -U) changes sign."""
    kappa = strains / section.piezo_fibre
    best = np.inf
    for u in (voltage, -voltage):
        for sign in (1.0, -1.0):
            t = section.tangent(sign * kappa, np.full_like(kappa, u))
            idx = np.flatnonzero(np.sign(t[:-1]) != np.sign(t[1:]))
            if idx.size:
                best = min(best, strains[idx[0]])
    return best


@pytest.mark.parametrize("voltage,expected", [(0.0, 1.45e-4), (100.0, 1.18e-4)])
def test_section_law_maximum_of_the_paper_setup_moves_with_the_voltage(voltage, expected):
    """The moment-curvature law of the patched section peaks at 1.45e-4 strain at U = 0 and at
    1.18e-4 on the unfavourable half-cycle at 100 V (docs/fem.md); checked on a strain grid."""
    from piezobeam.system import default_system, segments
    from piezobeam.system.section import moment_peak_strain

    system = default_system()
    limit = moment_peak_strain(system, voltage)
    assert limit == pytest.approx(expected, rel=5e-3)
    section = next(seg.section for seg in segments(system) if seg.section.is_active)
    strains = np.linspace(1e-6, 3e-4, 300001)
    assert _tangent_zero_on_a_grid(section, voltage, strains) == pytest.approx(limit, abs=2e-9)


def test_section_law_without_softening_never_peaks():
    from piezobeam.system import default_system
    from piezobeam.system.section import moment_peak_strain

    system = default_system()
    linear = system.with_materials(*(replace(m, youngs_modulus_2=0.0, d31_2=0.0, youngs_modulus_1=0.0, d31_1=0.0)
                                     for m in system.materials))
    assert moment_peak_strain(linear, 100.0) == np.inf
    assert moment_peak_strain(system.without_patches()) == np.inf


def test_d31_from_gammas_inverts_eq9():
    """d31^(1), d31^(2) from gamma_1, gamma_2 give back the material's gammas (eq. 9)."""
    from dataclasses import replace

    from piezobeam.system.convention import d31_1_from_gamma1, d31_2_from_gamma2

    m = replace(default_system().material("PIC151"), youngs_modulus_1=3e14, d31_1=1e-6, d31_2=0.05)
    e0, e1, e2, d0 = m.youngs_modulus, m.youngs_modulus_1, m.youngs_modulus_2, m.d31
    d1 = d31_1_from_gamma1(m.gamma1, e0, e1, d0)
    d2 = d31_2_from_gamma2(m.gamma2, e0, e1, e2, d0, d1)
    assert d1 == pytest.approx(m.d31_1, rel=1e-12)
    assert d2 == pytest.approx(m.d31_2, rel=1e-12)
    back = replace(m, d31_1=d1, d31_2=d2)
    assert (back.gamma1, back.gamma2) == pytest.approx((m.gamma1, m.gamma2), rel=1e-14)
