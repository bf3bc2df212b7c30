"""System files: parsing, units, the embedded default, and every bad input named."""

import textwrap

import pytest

from piezobeam.errors import ConfigError
from piezobeam.system import default_system, dumps, load, loads

GOOD = textwrap.dedent(
    """
    [beam]
    length = "400 mm"
    width = "25 mm"
    thickness = "3 mm"
    density = "7.8 g/cm^3"
    youngs_modulus = "208.9 GPa"
    left = "clamped"
    right = "free"

    [[patches]]
    start = "165 mm"
    length = "70 mm"
    thickness = "1 mm"
    faces = "both"
    material = "PIC151"

    [materials.PIC151]
    density = 7790
    youngs_modulus = "66.7 GPa"
    d31 = "-210 pm/V"

    [damping]
    alpha = 0.15
    beta = "3.165 us"
    """
)


def replace_line(text, old, new):
    assert old in text
    return text.replace(old, new)


def test_units_are_converted_to_si():
    s = loads(GOOD)
    assert s.beam.length == pytest.approx(0.4)
    assert s.beam.density == pytest.approx(7800.0)
    assert s.beam.youngs_modulus == pytest.approx(2.089e11)
    assert s.material("PIC151").d31 == pytest.approx(-2.1e-10)
    assert s.damping.beta == pytest.approx(3.165e-6)
    assert s.convention == "consistent"


def test_default_is_the_paper_setup():
    s = default_system()
    assert s.convention == "paper"
    assert s.beam.length == 0.4 and s.beam.thickness == 0.003
    (p,) = s.patches
    assert (p.start, p.end, p.faces) == (0.165, pytest.approx(0.235), "both")
    m = s.material("PIC151")
    assert m.youngs_modulus_2 == -1.4e18 and m.d31_2 == -0.03596
    assert s.measurement_point == pytest.approx(0.37)


def test_dump_round_trips():
    s = default_system()
    assert loads(dumps(s)) == s


BAD = [
    # (old, new, field named in the message)
    ('length = "400 mm"\n', "", "beam.length"),
    ('width = "25 mm"', 'width = "25 mm"\ncolour = "red"', "beam.colour"),
    ('thickness = "3 mm"', 'thickness = "three"', "beam.thickness"),
    ('thickness = "3 mm"', 'thickness = "3 kg"', "beam.thickness"),
    ('thickness = "3 mm"', "thickness = nan", "beam.thickness"),
    ('thickness = "3 mm"', "thickness = -0.003", "beam.thickness"),
    ('right = "free"', 'right = "glued"', "beam.right"),
    ('start = "165 mm"', 'start = "380 mm"', "patches[0].length"),
    ('start = "165 mm"', 'start = "-5 mm"', "patches[0].start"),
    ('material = "PIC151"', 'material = "PZT5H"', "patches[0].material"),
    ('faces = "both"', 'faces = "left"', "patches[0].faces"),
    ('d31 = "-210 pm/V"', 'd31 = "-210 pm"', "materials.PIC151.d31"),
    ("alpha = 0.15", "alpha = -0.15", "damping.alpha"),
    ('left = "clamped"', 'left = "free"', "beam.allow_rigid_modes"),
]


@pytest.mark.parametrize("old,new,field", BAD)
def test_bad_input_names_field_and_file(old, new, field, tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text(replace_line(GOOD, old, new))
    with pytest.raises(ConfigError) as err:
        load(path)
    assert err.value.field == field
    assert str(path) in str(err.value)


def test_overlapping_patches_on_one_face():
    text = GOOD + textwrap.dedent(
        """
        [[patches]]
        start = "200 mm"
        length = "50 mm"
        thickness = "1 mm"
        faces = "top"
        material = "PIC151"
        """
    )
    with pytest.raises(ConfigError, match="overlaps patches"):
        loads(text, source="two.toml")
    # the same patch on the other face of a top-only patch is fine
    ok = replace_line(text, 'faces = "both"', 'faces = "bottom"')
    assert len(loads(ok).patches) == 2


def test_free_free_allowed_when_said():
    text = replace_line(GOOD, 'left = "clamped"', 'left = "free"\nallow_rigid_modes = true')
    assert loads(text).beam.has_rigid_modes


def test_syntax_error_and_missing_file(tmp_path):
    with pytest.raises(ConfigError, match="TOML"):
        loads("[beam\n", source="x.toml")
    with pytest.raises(ConfigError, match="cannot read"):
        load(tmp_path / "missing.toml")


def test_rigid_mode_detection():
    from piezobeam.system import Beam

    cases = {("free", "free"): True, ("pinned", "free"): True, ("sliding", "free"): True,
             ("sliding", "sliding"): True, ("clamped", "free"): False, ("pinned", "pinned"): False,
             ("pinned", "sliding"): False, ("clamped", "sliding"): False}
    for (l, r), rigid in cases.items():
        assert Beam(1, 1, 1, 1, 1, l, r).has_rigid_modes is rigid, (l, r)


def _numeric_leaves(node, prefix=""):
    if isinstance(node, dict):
        for key, value in node.items():
            yield from _numeric_leaves(value, f"{prefix}.{key}" if prefix else key)
    elif isinstance(node, list):
        for i, value in enumerate(node):
            yield from _numeric_leaves(value, f"{prefix}[{i}]")
    elif isinstance(node, (int, float)) and not isinstance(node, bool):
        yield prefix, float(node)


def test_field_dimension_is_the_unit_the_loader_reads():
    """Every number of a system file, written again as text in the unit field_dimension
    names, loads as the same number (a wrong unit, e.g. mm for m, would not); paths naming
    no number give None."""
    import tomllib

    import tomli_w

    from piezobeam.system.files import dumps, field_dimension, loads
    from piezobeam.system.units import DIMENSIONS

    base = tomllib.loads(dumps(default_system()))
    leaves = [(p, v) for p, v in _numeric_leaves(base) if p != "beam.allow_rigid_modes"]
    assert any(p.startswith("patches[") for p, _ in leaves) and any(p.startswith("materials.") for p, _ in leaves)
    for path, value in leaves:
        kind = field_dimension(path)
        assert kind in DIMENSIONS, path
        doc = tomllib.loads(dumps(default_system()))
        node, steps = doc, path.replace("[", ".").replace("]", "").split(".")
        for step in steps[:-1]:
            node = node[int(step)] if step.isdigit() else node[step]
        node[steps[-1]] = f"{value!r} {DIMENSIONS[kind]}".strip()
        again = tomllib.loads(dumps(loads(tomli_w.dumps(doc))))
        node = again
        for step in steps:
            node = node[int(step)] if step.isdigit() else node[step]
        assert float(node) == pytest.approx(value, rel=1e-12), path
    for path in ("beam.left", "convention", "patches[0].material", "materials.PIC151", "nowhere.length"):
        assert field_dimension(path) is None, path
