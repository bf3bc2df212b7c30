"""Every code block of the README and of docs/*.md runs as written.

A page's blocks run in order, in a temporary working directory (so that files they write do
not land in the tree) that holds the project's ``examples/`` and a ``beam.toml`` with the
embedded default system (the pages' "your own file"):

- ``python`` blocks run in one namespace per page (a later block may use an earlier one's
  names);
- a ``toml file=NAME`` block is written to NAME before the page's code runs, so that the code
  can read the file it shows;
- in every other block, each line that starts with ``piezobeam`` (optionally after ``$ ``,
  with ``\\`` continuations) runs through the command line, in-process.  It must exit 0,
  unless the block prints ``error:`` right after it: then it must fail (status 1 for a
  computation, 2 for bad input) with an error line that opens as the page's does, up to its
  second colon (``error: --count:``, ``error: at 100 V, 15.58 Hz:``).  Every number with a
  decimal point or an exponent in the output lines the page shows (but lines with ``...``,
  which abridge) must be in what the command prints, as printed: the page's figures are the
  program's.

A block fenced with ``no-run`` among its flags is shown but not executed (for code that needs a
user's own files, a cluster, or the whole report, which tests/test_report_*.py run).
"""

from __future__ import annotations

import glob
import re
import shlex
import shutil
from dataclasses import dataclass
from pathlib import Path

import matplotlib
import pytest
from click.testing import CliRunner

matplotlib.use("Agg")

ROOT = Path(__file__).resolve().parents[1]
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
BLOCK = re.compile(r"^```(?P<flags>[^\n]*)\n(?P<code>.*?)^```", re.S | re.M)
QUIET = ("python", "toml", "json")  # blocks that are not transcripts of commands


@dataclass(frozen=True)
class Step:
    """A runnable piece of a page: ``python`` code, or a ``command`` line of a transcript with
    the opening of the ``error:`` line shown after it (or None) and the output lines shown."""

    kind: str
    code: str
    error: str | None = None
    shown: tuple[str, ...] = ()


def _steps(page: Path) -> list[Step]:
    """The page's runnable blocks, in order."""
    steps: list[Step] = []
    for m in BLOCK.finditer(page.read_text(encoding="utf-8")):
        flags = m["flags"].split()
        if "no-run" in flags:
            continue
        if flags[:1] == ["python"]:
            steps.append(Step("python", m["code"]))
            continue
        if flags[:1] and flags[0] in QUIET:
            continue
        steps += _transcript(m["code"].splitlines())
    return steps


def _transcript(lines: list[str]) -> list[Step]:
    steps: list[Step] = []
    i = 0
    while i < len(lines):
        line = lines[i].strip().removeprefix("$ ")
        i += 1
        if not line.startswith("piezobeam "):
            continue
        while line.endswith("\\") and i < len(lines):
            line = line[:-1] + " " + lines[i].strip()
            i += 1
        shown = []
        while i < len(lines) and not lines[i].strip().removeprefix("$ ").startswith("piezobeam "):
            shown.append(lines[i].strip())
            i += 1
        error = _opening(shown[0]) if shown and shown[0].startswith("error:") else None
        steps.append(Step("command", line, error, tuple(shown)))
    return steps


def _opening(error: str) -> str:
    """``error: WHERE:`` of an error line: the part that names the field or the state."""
    parts = error.split(":", 2)
    return ":".join(parts[:2]) + ":"


def _files(page: Path) -> dict[str, str]:
    out = {}
    for m in BLOCK.finditer(page.read_text(encoding="utf-8")):
        flags = m["flags"].split()
        names = [f.removeprefix("file=") for f in flags if f.startswith("file=")]
        if names:
            out[names[0]] = m["code"]
    return out


PAGES_WITH_CODE = [p for p in PAGES if _steps(p)]


def test_there_are_examples_to_run():
    assert ROOT.joinpath("README.md") in PAGES_WITH_CODE
    kinds = {step.kind for page in PAGES_WITH_CODE for step in _steps(page)}
    assert len(PAGES_WITH_CODE) >= 5 and kinds == {"python", "command"}


def test_transcripts_are_read_as_commands():
    steps = _steps_of_text("```console\n$ piezobeam fem modes \\\n    --count 3   # three\nfirst line\n"
                           "$ piezobeam modes --count 0\nerror: --count: must be positive\n```\n"
                           "```console no-run\n$ piezobeam report\n```\n")
    assert steps == [Step("command", "piezobeam fem modes  --count 3   # three", None, ("first line",)),
                     Step("command", "piezobeam modes --count 0", "error: --count:",
                          ("error: --count: must be positive",))]
    assert _numbers("f 15.58 Hz: 7.7139e-03 m, 2.5e-16 m, 0.000e+00, 12 steps, 0.5 s") == [
        "15.58", "7.7139e-03", "0.000e+00", "0.5"]


def _steps_of_text(text: str):
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        page = Path(tmp) / "page.md"
        page.write_text(text, encoding="utf-8")
        return _steps(page)


NUMBER = re.compile(r"[-+]?(?:\d+\.\d*(?:e[-+]?\d+)?|\d+e[-+]?\d+)")


def _numbers(text: str) -> list[str]:
    """The numbers of a line that carry digits worth quoting: with a decimal point or an
    exponent, and not round-off (a nonzero magnitude below 1e-12, such as the 2e-16 second
    harmonic of a symmetric layout, changes with the order of summation)."""
    return [n for n in NUMBER.findall(text) if float(n) == 0.0 or abs(float(n)) >= 1e-12]


def _run_command(step: Step, where: str) -> None:
    """Run a transcript's command; every number shown in an output line without ``...`` must
    be in what the command prints, as printed."""
    from piezobeam.cli.main import cli

    words = shlex.split(step.code, comments=True)[1:]
    args = [a for w in words for a in (sorted(glob.glob(w)) or [w] if any(c in w for c in "*?[") else [w])]
    result = CliRunner().invoke(cli, args, catch_exceptions=False)
    printed = result.stdout + result.stderr
    if step.error is None:
        assert result.exit_code == 0, f"{where}: `{step.code}` exited {result.exit_code}: {result.stderr[-2000:]}"
    else:
        assert result.exit_code in (1, 2) and result.stderr.startswith(step.error), \
            f"{where}: `{step.code}` should fail with {step.error!r}; exit {result.exit_code}: {result.stderr[-500:]}"
    stale = [(line, n) for line in step.shown if "..." not in line and "…" not in line
             for n in _numbers(line) if n not in printed]
    assert not stale, (f"{where}: `{step.code}` no longer prints what the page shows: {stale[:5]}; "
                       f"it printed:\n{printed[-3000:]}")


@pytest.mark.parametrize("page", PAGES_WITH_CODE, ids=lambda p: p.name)
def test_page_examples_run(page, tmp_path, monkeypatch):
    from piezobeam.system import default_system, dumps

    monkeypatch.chdir(tmp_path)
    shutil.copytree(ROOT / "examples", tmp_path / "examples")
    (tmp_path / "beam.toml").write_text(dumps(default_system()), encoding="utf-8")
    for name, text in _files(page).items():
        (tmp_path / name).write_text(text, encoding="utf-8")
    namespace: dict = {"__name__": f"docs_{page.stem}"}
    for i, step in enumerate(_steps(page)):
        where = f"{page.relative_to(ROOT)}, step {i + 1}"
        if step.kind == "command":
            _run_command(step, where)
            continue
        try:
            exec(compile(step.code, f"{page.name}[{where}]", "exec"), namespace)
        except Exception as err:  # pragma: no cover - the message is the test's report
            pytest.fail(f"{where}: {type(err).__name__}: {err}")
    import matplotlib.pyplot as plt

    plt.close("all")
