"""The single-harmonic fold, top, peak and sweep tools with non-linear damping
mu2 p^2 p' + mu3 p'^3 (d_eq = d + mu2 A^2/4 + 3/4 mu3 Omega^2 A^2), checked against the
amplitude polynomial on a fine grid, the residual's Jacobian and time integration."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from piezobeam.hb import SingleModeOscillator, frequency_response, harmonic_balance
from piezobeam.hb.path import sweep_path
from piezobeam.hb.peaks import reachable_peak, resonance_top
from piezobeam.hb.stability import residual_jacobian

CASES = [dict(mu2=0.02), dict(mu3=0.02), dict(mu2=0.01, mu3=0.01)]
U = 0.05


def duffing(**kw):
    return SingleModeOscillator(m=1.0, d=0.02, c=1.0, eps1=0.1, f=1.0, **kw)


def integrate(osc, omega, start, periods=400):
    """Amplitude of the fundamental over the last 20 periods of eq. (26) integrated by DOP853."""
    def rhs(t, y):
        p, v = y
        force = osc.f * U * np.cos(omega * t)
        return [v, (force - (osc.d + osc.mu2 * p * p + osc.mu3 * v * v) * v - osc.c * p
                    - osc.eps1 * p**3) / osc.m]
    T = 2 * np.pi / omega
    t = np.linspace((periods - 20) * T, periods * T, 20 * 64, endpoint=False)
    sol = solve_ivp(rhs, (0, periods * T), start, method="DOP853", rtol=1e-10, atol=1e-12, t_eval=t)
    c = 2 * np.mean(sol.y[0] * np.exp(-1j * omega * t))
    return abs(c)


@pytest.mark.parametrize("kw", CASES)
def test_top_is_the_largest_root_of_the_polynomial(kw):
    """reachable_peak / resonance_top against the maximum of the polynomial's roots over a
    fine grid (harmonic_balance, independent of the top construction)."""
    osc = duffing(**kw)
    grid = np.linspace(0.9, 1.3, 40001)
    A = harmonic_balance(osc, omega=grid, voltage=U).modal_amplitude
    i = np.unravel_index(np.nanargmax(A), A.shape)
    a_top, w_top = resonance_top(osc, [U])
    a_peak, w_peak = reachable_peak(osc, [U])
    assert a_top[0] == pytest.approx(A[i], rel=1e-7)
    assert w_top[0] == pytest.approx(grid[i[0]], abs=2e-5)
    assert (a_peak[0], w_peak[0]) == pytest.approx((a_top[0], w_top[0]), rel=1e-9)
    assert a_top[0] < 2.15  # below the constant-d top: the damping grows with the amplitude


@pytest.mark.parametrize("kw", CASES)
def test_folds_are_saddle_nodes_and_the_jumps_land_where_time_integration_does(kw):
    osc = duffing(**kw)
    fr = frequency_response(osc, voltage=U, omega_band=(0.9, 1.3))
    assert [j.sweep for j in fr.jumps] == ["down", "up"]
    for jump in fr.jumps:
        a, b = jump.from_modal_amplitude * np.cos(jump.from_phase), jump.from_modal_amplitude * np.sin(jump.from_phase)
        J = residual_jacobian(osc, omega=jump.omega, voltage=U, a=a, b=b)
        assert abs(np.linalg.det(J)) <= 1e-7 * np.abs(J).max() ** 2  # vertical tangent
        # the steady-state count changes across it (the roots of the polynomial, independently)
        below, above = harmonic_balance(osc, omega=[jump.omega * (1 - 1e-4), jump.omega * (1 + 1e-4)],
                                        voltage=U).count
        assert {below, above} == {1, 3}
        # time integration: on the branch's side the fold state stays, past it it jumps there
        step = -2e-3 if jump.sweep == "up" else 2e-3
        start = [a, jump.omega * b]
        for omega, target in ((jump.omega * (1 + step), jump.from_modal_amplitude),
                              (jump.omega * (1 - step), jump.to_modal_amplitude)):
            st = harmonic_balance(osc, omega=omega, voltage=U)
            stable = st.modal_amplitude[st.stable & np.isfinite(st.modal_amplitude)]
            expected = stable[np.argmin(np.abs(stable - target))]
            # 1e-2: the single-harmonic truncation (eps1 A^2 / c ~ 0.15 here)
            assert integrate(osc, omega, start) == pytest.approx(expected, rel=1e-2)
        assert abs(jump.to_modal_amplitude - jump.from_modal_amplitude) > 0.3 * jump.from_modal_amplitude


@pytest.mark.slow
def test_sweep_path_against_a_slow_swept_time_integration():
    """The stepped sweep of sweep_path against eq. (26) integrated through the same frequency
    steps (each from the previous end state): same jump frequency within one step."""
    osc = duffing(mu2=0.01, mu3=0.01)
    grid = np.linspace(1.03, 1.08, 26)
    path = sweep_path(osc, voltage=U, omega_band=(1.03, 1.08), direction="up", points=grid.size)
    start = harmonic_balance(osc, omega=grid[0], voltage=U)
    y = [start.modal_amplitude[0] * np.cos(start.phase[0]), grid[0] * start.modal_amplitude[0] * np.sin(start.phase[0])]
    amplitude = []
    for omega in grid:
        def rhs(t, s, omega=omega):
            p, v = s
            return [v, U * np.cos(omega * t) - (osc.d + osc.mu2 * p * p + osc.mu3 * v * v) * v - p - osc.eps1 * p**3]
        T = 2 * np.pi / omega
        n = 120
        t = np.linspace((n - 10) * T, n * T, 640, endpoint=False)
        sol = solve_ivp(rhs, (0, n * T), y, method="DOP853", rtol=1e-9, atol=1e-12, t_eval=t, dense_output=True)
        y = sol.sol(n * T)
        amplitude.append(abs(2 * np.mean(sol.y[0] * np.exp(-1j * omega * t))))
    amplitude = np.array(amplitude)
    drop = np.flatnonzero(np.diff(amplitude) < -0.3)[0]
    fold = path.jumps[0].omega
    step = grid[1] - grid[0]
    assert grid[drop] - step <= fold <= grid[drop + 1] + step
    assert amplitude[:drop + 1].max() == pytest.approx(path.peak_modal_amplitude, rel=0.02)


def test_top_and_fold_sensitivities_against_central_differences():
    """The implicit derivatives identify's backbone uses, for every coefficient including
    mu2, mu3, against central differences of the top and the fold located afresh."""
    from dataclasses import replace

    from piezobeam.hb.folds import fold_sensitivity, top_sensitivity
    from piezobeam.hb.frf import fold_points

    osc = duffing(mu2=0.01, mu3=0.01)
    names = ("d", "c", "eps1", "g", "mu2", "mu3")
    a, w = resonance_top(osc, [U])
    top = top_sensitivity(osc, U, a[0] ** 2, omega_squared=w[0] ** 2, names=names)

    def fold_x(o):
        _, A, _ = fold_points(o, U, omega_band=(1.055, 1.07), x_range=(0.5, 4.0))
        return A[0] ** 2

    W, A, _ = fold_points(osc, U, omega_band=(1.055, 1.07), x_range=(0.5, 4.0))
    fold = fold_sensitivity(osc, U, A[0] ** 2, omega_squared=W[0] ** 2, names=names)
    for i, name in enumerate(names):
        h = 1e-4 * (abs(getattr(osc, name)) or 0.01)
        up, down = replace(osc, **{name: getattr(osc, name) + h}), replace(osc, **{name: getattr(osc, name) - h})
        fd_top = (resonance_top(up, [U])[0][0] ** 2 - resonance_top(down, [U])[0][0] ** 2) / (2 * h)
        assert top[i] == pytest.approx(fd_top, rel=1e-5, abs=1e-8 * abs(top).max())
        fd_fold = (fold_x(up) - fold_x(down)) / (2 * h)
        assert fold[i] == pytest.approx(fd_fold, rel=1e-4, abs=1e-8 * abs(fold).max())


@pytest.mark.slow
def test_cli_frf_single_mode_with_and_without_harmonics_agree_with_nonlinear_damping(tmp_path):
    """A system file with both damping keys: the single-harmonic frf (folds of this module)
    and the single-mode --harmonics path (the engine on the one-mode Ritz adapter, whose
    rate terms are a second implementation) give the same folds."""
    import json
    from dataclasses import replace

    from click.testing import CliRunner

    from piezobeam.cli.main import cli as main
    from piezobeam.system import default_system
    from piezobeam.system.files import dumps

    system = default_system()
    mat = replace(system.material("PIC151"), strain_damping_2=3e11, rate_damping_3=1.7e10)
    file = tmp_path / "lossy.toml"
    file.write_text(dumps(system.with_materials(mat)))
    args = [str(file), "--voltage", "100", "--band", "15.3", "15.7", "--json"]
    single = CliRunner().invoke(main, ["frf", *args])
    engine = CliRunner().invoke(main, ["frf", *args, "--harmonics", "3"])
    assert single.exit_code == 0 and engine.exit_code == 0, single.output + engine.output
    jumps = sorted((j["frequency_hz"], j["from_m"]) for j in json.loads(single.output)["jumps"])
    folds = sorted((b["frequency_hz"], b["amplitude_m"]) for b in json.loads(engine.output)["bifurcations"]
                   if b["kind"] == "fold")
    assert len(jumps) == len(folds) == 2
    for (f1, a1), (f2, a2) in zip(jumps, folds):
        assert f1 == pytest.approx(f2, rel=1e-5)
        assert a1 == pytest.approx(a2, rel=1e-3)  # H = 1 against H = 3


@pytest.mark.slow
def test_automatic_rk4_step_accounts_for_strong_nonlinear_damping():
    """p'' + 0.02 p' + p + 100 p'^3 = 100 cos t: the rate damping's linearised rate
    3 mu3 (Omega A)^2 ~ 360 /s is 18 000 times the linear one.  The automatic step count
    covers it (the linear bound alone, 160 steps, is refused as unstable), and the RK4
    fundamental matches DOP853 of the same equation and a run at twice the steps."""
    from dataclasses import replace

    from piezobeam.errors import PiezobeamError
    from piezobeam.integrate import simulate
    from piezobeam.integrate.examples import single_mode

    model = replace(single_mode(d=0.02), damping_rate=100.0 * np.ones((1, 1, 1, 1)))
    f = 1 / (2 * np.pi)
    auto = simulate(model, point=0.0, frequency_hz=f, voltage=100.0, tol=1e-9)
    twice = simulate(model, point=0.0, frequency_hz=f, voltage=100.0, tol=1e-9,
                     steps_per_period=2 * auto.steps_per_period)
    assert auto.settled.all() and twice.settled.all()
    assert auto.harmonics[1] == pytest.approx(twice.harmonics[1], rel=1e-7)
    with pytest.raises(PiezobeamError, match="steps_per_period=160"):
        simulate(model, point=0.0, frequency_hz=f, voltage=100.0, steps_per_period=160)

    def rhs(t, y):
        return [y[1], 100.0 * np.cos(t) - 0.02 * y[1] - y[0] - 100.0 * y[1] ** 3]

    def jac(t, y):
        return [[0.0, 1.0], [-1.0, -0.02 - 300.0 * y[1] ** 2]]
    # 120 periods from rest: settled to 5e-7 (against 200 periods)
    t = np.linspace(2 * np.pi * 116, 2 * np.pi * 120, 1024, endpoint=False)
    sol = solve_ivp(rhs, (0, t[-1] + 1), [0.0, 0.0], method="LSODA", jac=jac, rtol=1e-9, atol=1e-12, t_eval=t)
    fundamental = abs(2 * np.mean(sol.y[0] * np.exp(-1j * t)))
    assert auto.harmonics[1] == pytest.approx(fundamental, rel=2e-6)
