"""Random system files, measurement files and option values thrown at the command line.

Property: a command ends with exit 0 and finite output, or with exactly one ``error:``
line and exit 2 -- never a traceback, a hang (each case runs under an alarm) or a NaN.
The cases run in-process through click's CliRunner, so that the whole test stays fast;
hypothesis is derandomized so that CI sees the same cases every run.
"""

from __future__ import annotations

import re
import signal
from contextlib import contextmanager

import pytest

hypothesis = pytest.importorskip("hypothesis")
from click.testing import CliRunner  # noqa: E402
from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from piezobeam.cli.main import cli  # noqa: E402
from piezobeam.system import default_system, dumps  # noqa: E402

SECONDS_PER_CASE = 20
PAPER = dumps(default_system())
NUMERIC_LINES = [i for i, line in enumerate(PAPER.splitlines())
                 if re.match(r"^\w+ = [-+0-9.e]+$", line) or line.lstrip().startswith("{")]
UNITS = ["mm", "m", "um", "km", "GPa", "Pa", "kg/m^3", "g/cm**3", "pm/V", "m/V", "Hz", "rad/s", "rpm", "s",
         "1/s", "V", "kg", "parsec", "furlong", "m**2", "(m)", "m/", "**2", "", "mm mm", "degC"]
NUMBERS = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.floats(min_value=-1e3, max_value=1e3),
    st.sampled_from([0, -1, 1e-300, 1e300, 2**1000, 10**400, 1e-7, 3.0]),
)


class _Timeout(BaseException):
    """Raised by the alarm: a BaseException, so that the command's error handling lets it through."""


@contextmanager
def _alarm(seconds):
    def ring(signum, frame):
        raise _Timeout(f"no answer within {seconds} s")

    old = signal.signal(signal.SIGALRM, ring)
    signal.alarm(seconds)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)


def _value_text(draw):
    kind = draw(st.sampled_from(["number", "quantity", "text"]))
    if kind == "number":
        v = draw(NUMBERS)
        return repr(v) if isinstance(v, float) else str(v)
    if kind == "quantity":
        return f'"{draw(NUMBERS)!r} {draw(st.sampled_from(UNITS))}"'
    return '"' + draw(st.text(alphabet="0123456789.e+-*/^() abcmkgsVHz", max_size=24)) + '"'


@st.composite
def system_files(draw):
    """The paper's file with a few values replaced, a line dropped, or raw bytes."""
    kind = draw(st.sampled_from(["edit", "edit", "edit", "drop", "bytes", "supports", "scale"]))
    lines = PAPER.splitlines()
    if kind == "bytes":
        return draw(st.binary(max_size=200))
    if kind == "drop":
        del lines[draw(st.integers(0, len(lines) - 1))]
    elif kind == "scale":  # a valid system unlike the paper's: every length scaled
        factor = draw(st.sampled_from([0.1, 0.5, 2.0, 10.0]))
        for key in ("length", "width", "thickness", "start", "point"):
            lines = [re.sub(rf"\b{key} = ([-+0-9.e]+)", lambda m: f"{key} = {float(m.group(1)) * factor!r}", line)  # noqa: B023 - re.sub calls it here
                     for line in lines]
    elif kind == "supports":
        for side in ("left", "right"):
            i = next(j for j, line in enumerate(lines) if line.startswith(f"{side} ="))
            lines[i] = f'{side} = "{draw(st.sampled_from(["clamped", "free", "pinned", "sliding", "glued"]))}"'
        lines.insert(lines.index("[beam]") + 1, f"allow_rigid_modes = {draw(st.sampled_from(['true', 'false']))}")
    else:
        for _ in range(draw(st.integers(1, 3))):
            i = draw(st.sampled_from(NUMERIC_LINES))
            if lines[i].lstrip().startswith("{"):
                key = draw(st.sampled_from(["start", "length", "thickness"]))
                lines[i] = re.sub(rf"{key} = [^,]+", f"{key} = {_value_text(draw)}", lines[i])
            else:
                lines[i] = f"{lines[i].split(' = ')[0]} = {_value_text(draw)}"
    return ("\n".join(lines) + "\n").encode("utf-8")


@st.composite
def measurement_files(draw):
    unit = draw(st.sampled_from(["mm", "mm", "um", "m", "kg", "furlongz", "2**1000"]))
    freq = draw(st.sampled_from(["Hz", "Hz", "kHz", "rad/s", "rpm", "s"]))
    value = st.one_of(st.floats(min_value=0.1, max_value=10.0), st.floats(min_value=0.1, max_value=10.0), NUMBERS)
    rows = draw(st.lists(st.tuples(value, value), min_size=0, max_size=6))
    text = f"voltage_V,frequency_{freq},amplitude_{unit},point_mm\n"
    f = draw(st.sampled_from(["15.58", "15.58", "97.876", "0", "-3", "nan", "1e300"]))
    text += "".join(f"{u!r},{f},{a!r},370\n" for u, a in rows)
    return text.encode("utf-8")


# Mostly values a command accepts (so that the computations run), sometimes hostile ones.
GOOD_OPTION = st.one_of(st.floats(min_value=0.5, max_value=200.0).map(repr),
                        st.sampled_from(["1", "15.58", "97.876 rad/s", "934.65 rpm", "0.0156 kHz", "30 V"]))
BAD_OPTION = st.one_of(st.floats(allow_nan=True, allow_infinity=True).map(repr),
                       st.sampled_from(["0", "1e9", "1e300", "-1", "nan", "mm", "2**1000 V",
                                        "(10**10)**(10**10) Hz", "12 kg", "1e-300"]))
OPTION = st.one_of(GOOD_OPTION, GOOD_OPTION, GOOD_OPTION, GOOD_OPTION, BAD_OPTION)


@st.composite
def command_lines(draw, tmp):
    """A command, its option values and the files it reads (written under ``tmp``)."""
    system = tmp / "system.toml"
    system.write_bytes(draw(system_files()) if draw(st.integers(0, 2)) else PAPER.encode())
    data = tmp / "data.csv"
    data.write_bytes(draw(measurement_files()))
    command = draw(st.sampled_from(["check", "modes", "response", "frf", "simulate", "identify", "synth",
                                    "fem"]))
    if command == "check":
        return ["config", "check", str(system)]
    if command == "modes":
        return ["modes", str(system), "--count", draw(st.sampled_from(["1", "3", "0", "1e3", "x"]))]
    if command == "response":
        return ["response", str(system), "--voltage", draw(OPTION), "--frequency", draw(OPTION),
                "--mode", draw(st.sampled_from(["1", "1", "2", "0"]))]
    if command == "frf":
        return ["frf", str(system), "--voltage", draw(OPTION), "--points", "25"]
    if command == "simulate":
        return ["simulate", str(system), "--voltage", draw(OPTION), "--frequency", draw(OPTION),
                "--periods", draw(st.sampled_from(["6", "40", "1e10", "x"]))]
    if command == "synth":
        return ["synth", str(system), "--voltage-range", draw(OPTION), draw(OPTION), "--count", "4",
                "--frequency", draw(OPTION), "--out", str(tmp / "synth.csv"), "--force"]
    if command == "fem":
        return ["fem", "modes", str(system), "--count", draw(st.sampled_from(["1", "3", "0"])),
                "--elements", draw(st.sampled_from(["20", "40", "2", "1e9"]))]
    return ["identify", str(data), "--config", str(system), "--fit", "d31_2", "--starts", "1"]


def _check(args, result):
    out, err = result.stdout, result.stderr
    assert "Traceback" not in out + err, (args, err)
    if result.exit_code == 0:
        assert not re.search(r"\b(nan|inf)\b", out, re.IGNORECASE), (args, out)
        return
    lines = [line for line in err.splitlines() if line.strip()]
    assert result.exit_code == 2, (args, result.exit_code, err)
    assert len(lines) == 1 and lines[0].startswith("error:"), (args, err)


@settings(max_examples=300, deadline=None, derandomize=True, database=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(data=st.data())
def test_random_input_gives_an_answer_or_one_error_line(tmp_path, data):
    args = data.draw(command_lines(tmp_path))
    with _alarm(SECONDS_PER_CASE):
        result = CliRunner().invoke(cli, args, catch_exceptions=False)
    _check(args, result)
