"""Uniform beams: every pair of supports against published beta*L values and asymptotes.

References (SPEC.md, "references no one here wrote"): clamped-free 1.875104069, 4.694091133,
7.854757438, 10.99554073; clamped-clamped (= free-free elastic) 4.730040745, 7.853204624,
10.99560784; pinned-pinned n pi; clamped-pinned (= pinned-free elastic) 3.926602312,
7.068582745.  Pairs with a sliding end follow from symmetry: a beam of length L with a
sliding end is the symmetric half of a beam of length 2L, so its beta*L are half of that
beam's symmetric-mode values (clamped-sliding: CC modes 1, 3; free-sliding: FF elastic
modes 1, 3; pinned-sliding: (2n - 1) pi / 2; sliding-sliding: n pi).  Pinned-free is the
antisymmetric half of free-free (FF elastic modes 2, 4 halved = the clamped-pinned values).
"""

import math

import numpy as np
import pytest

from piezobeam.errors import ConfigError
from piezobeam.modal import exact_modes_of_segments

CF = [1.875104069, 4.694091133, 7.854757438, 10.99554073]
CC = [4.730040745, 7.853204624, 10.99560784]
CP = [3.926602312, 7.068582745]
PI = math.pi

# (left, right): (number of rigid-body modes, beta*L of the first elastic modes)
REFERENCES = {
    ("clamped", "free"): (0, CF),
    ("clamped", "clamped"): (0, CC),
    ("free", "free"): (2, CC),
    ("pinned", "pinned"): (0, [PI, 2 * PI, 3 * PI, 4 * PI]),
    ("clamped", "pinned"): (0, CP),
    ("pinned", "free"): (1, CP),
    ("clamped", "sliding"): (0, [CC[0] / 2, CC[2] / 2]),
    ("free", "sliding"): (1, [CC[0] / 2, CC[2] / 2]),
    ("pinned", "sliding"): (0, [PI / 2, 3 * PI / 2, 5 * PI / 2]),
    ("sliding", "sliding"): (1, [PI, 2 * PI, 3 * PI]),
}

# Asymptotic beta*L of the n-th elastic mode, exact to rounding for n = 30 (error ~ e^-(beta L)).
ASYMPTOTES = {
    ("clamped", "free"): lambda n: (2 * n - 1) * PI / 2,
    ("clamped", "clamped"): lambda n: (2 * n + 1) * PI / 2,
    ("free", "free"): lambda n: (2 * n + 1) * PI / 2,
    ("pinned", "pinned"): lambda n: n * PI,
    ("clamped", "pinned"): lambda n: (4 * n + 1) * PI / 4,
    ("pinned", "free"): lambda n: (4 * n + 1) * PI / 4,
    ("clamped", "sliding"): lambda n: (4 * n - 1) * PI / 4,
    ("free", "sliding"): lambda n: (4 * n - 1) * PI / 4,
    ("pinned", "sliding"): lambda n: (2 * n - 1) * PI / 2,
    ("sliding", "sliding"): lambda n: n * PI,
}

LENGTH, EI, RHOA = 0.4, 11.75, 0.585


def beta_l(result):
    """beta*L of each mode from omega = (beta L)^2 / L^2 sqrt(EI / rhoA)."""
    return np.sqrt(result.omega * math.sqrt(RHOA / EI)) * LENGTH


def uniform(left, right, count, cuts=()):
    x = np.concatenate([[0.0], np.asarray(cuts, float), [LENGTH]])
    n = x.size - 1
    return exact_modes_of_segments(x, np.full(n, EI), np.full(n, RHOA), left, right, count)


@pytest.mark.parametrize("pair", sorted(REFERENCES))
@pytest.mark.parametrize("mirrored", [False, True])
def test_published_values(pair, mirrored):
    rigid, ref = REFERENCES[pair]
    left, right = pair[::-1] if mirrored else pair
    result = uniform(left, right, rigid + len(ref))
    assert result.success
    assert result.n_rigid == rigid
    np.testing.assert_array_equal(result.omega[:rigid], 0.0)
    np.testing.assert_allclose(beta_l(result)[rigid:], ref, rtol=1e-9)


@pytest.mark.parametrize("pair", sorted(ASYMPTOTES))
def test_mode_30_and_beyond_against_asymptotes(pair):
    rigid = REFERENCES[pair][0]
    n = np.arange(25, 41)
    result = uniform(*pair, rigid + 40)
    expected = np.array([ASYMPTOTES[pair](k) for k in n])
    np.testing.assert_allclose(beta_l(result)[rigid + n - 1], expected, rtol=1e-12)


@pytest.mark.parametrize("pair", [("clamped", "free"), ("free", "free"), ("pinned", "sliding")])
def test_cutting_a_uniform_beam_changes_nothing(pair):
    """Joints between identical segments, some of them minute, must leave the modes alone."""
    whole = uniform(*pair, 32)
    cuts = [1e-7, 0.05, 0.05 + 3e-6, 0.13, 0.2, 0.2 + 1e-9, 0.31, LENGTH - 2e-8]
    cut = uniform(*pair, 32, cuts)
    np.testing.assert_allclose(cut.omega, whole.omega, rtol=1e-12, atol=1e-9)
    x = np.linspace(0.0, LENGTH, 97)
    np.testing.assert_allclose(cut.shapes(x), whole.shapes(x), atol=1e-9 * np.abs(whole.shapes(x)).max())


def test_frequencies_ascending_and_converged():
    result = uniform("clamped", "free", 60)
    assert result.success and result.count == 60
    assert np.all(np.diff(result.omega) > 0)
    np.testing.assert_allclose(result.frequencies_hz, result.omega / (2 * math.pi))


@pytest.mark.parametrize("count", [0, -3, 2.5, "3", None])
def test_count_must_be_positive_integer(count):
    with pytest.raises(ConfigError, match="count"):
        uniform("clamped", "free", count)


@pytest.mark.parametrize("args, field", [
    (([0.0, 0.2, 0.1], [1.0, 1.0], [1.0, 1.0], "clamped", "free"), "x"),
    (([0.0, 0.4], [1.0, 1.0], [1.0], "clamped", "free"), "EI"),
    (([0.0, 0.4], [1.0], [-1.0], "clamped", "free"), "rhoA"),
    (([0.0, 0.4], [1.0], [1.0], "welded", "free"), "left"),
    (([0.0, 0.4], [1.0], [1.0], "clamped", "hinged"), "right"),
    (([0.0, np.nan], [1.0], [1.0], "clamped", "free"), "x"),
])
def test_invalid_segments_raise_config_error(args, field):
    with pytest.raises(ConfigError, match=field):
        exact_modes_of_segments(*args, count=2)
