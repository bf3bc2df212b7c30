"""Ritz (one mode, single-harmonic balance) against the FE time integration (paper Fig. 5)."""

import numpy as np
import pytest

from piezobeam.fem import Comparison, compare, ritz_vs_fe
from piezobeam.system import default_system


def test_compare_takes_two_curves():
    c = compare([10, 20, 30], [1e-3, 2e-3, 0.0], [1.01e-3, 1.98e-3, 0.0], 15.6, 0.37)
    np.testing.assert_allclose(c.relative_difference, [0.01, -0.01, 0.0])
    assert c.max_relative_difference == pytest.approx(0.01)
    assert c.plot().get_legend() is not None


def test_compare_rejects_mismatched_curves():
    from piezobeam.errors import PiezobeamError

    with pytest.raises(PiezobeamError, match="equal length"):
        compare([1, 2], [1.0], [1.0, 2.0])


def test_ritz_and_fe_agree_on_the_paper_set_up_near_the_first_resonance():
    """15.6 Hz at x = 370 mm on the paper's mesh: FE above one-mode Ritz by 0.1 % (5 V) to 2 % (20 V)."""
    pytest.importorskip("piezobeam.hb.mode")
    c = ritz_vs_fe(default_system(), 15.6, [5.0, 20.0], 0.37)
    assert isinstance(c, Comparison) and all(r.settled for r in c.responses)
    np.testing.assert_allclose(c.fe, [7.3006e-4, 2.6487e-3], rtol=5e-4)
    np.testing.assert_allclose(c.ritz, [7.2936e-4, 2.5983e-3], rtol=5e-4)
    assert 0 < c.relative_difference[0] < 3e-3
    assert 0.01 < c.relative_difference[1] < 0.03
