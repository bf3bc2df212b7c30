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
  second colon (``error: --count:``, ``error: at 100 V, 15.58 Hz:``).

A block fenced with ``no-run`` among its flags is shown but not executed (for code that needs a
user's own files, a cluster, or the whole report, which tests/test_report_*.py run).
"""

from __future__ import annotations

import glob
import re
import shlex
import shutil
from pathlib import Path

import matplotlib
import pytest
from click.testing import CliRunner

matplotlib.use("Agg")

ROOT = Path(__file__).resolve().parents[1]
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
BLOCK = re.compile(r"^```(?P<flags>[^\n]*)\n(?P<code>.*?)^```", re.S | re.M)
QUIET = ("python", "toml", "json")  # blocks that are not transcripts of commands


def _steps(page: Path) -> list[tuple[str, str, str | None]]:
    """(kind, code, expected error) of the page's runnable blocks, in order: kind is
    ``python`` or ``command``; the error is the opening of an ``error:`` line that follows
    the command in the transcript, or None."""
    steps: list[tuple[str, str, str | None]] = []
    for m in BLOCK.finditer(page.read_text(encoding="utf-8")):
        flags = m["flags"].split()
        if "no-run" in flags:
            continue
        if flags[:1] == ["python"]:
            steps.append(("python", m["code"], None))
            continue
        if flags[:1] and flags[0] in QUIET:
            continue
        lines = m["code"].splitlines()
        i = 0
        while i < len(lines):
            line = lines[i].strip().removeprefix("$ ")
            if line.startswith("piezobeam "):
                while line.endswith("\\") and i + 1 < len(lines):
                    i += 1
                    line = line[:-1] + " " + lines[i].strip()
                after = lines[i + 1].strip() if i + 1 < len(lines) else ""
                steps.append(("command", line, _opening(after) if after.startswith("error:") else None))
            i += 1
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
    kinds = {kind for page in PAGES_WITH_CODE for kind, _, _ in _steps(page)}
    assert len(PAGES_WITH_CODE) >= 5 and kinds == {"python", "command"}


def test_transcripts_are_read_as_commands():
    steps = _steps_of_text("```console\n$ piezobeam fem modes \\\n    --count 3   # three\nfirst line\n"
                           "$ piezobeam modes --count 0\nerror: --count: must be positive\n```\n"
                           "```console no-run\n$ piezobeam report\n```\n")
    assert steps == [("command", "piezobeam fem modes  --count 3   # three", None),
                     ("command", "piezobeam modes --count 0", "error: --count:")]


def _steps_of_text(text: str):
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        page = Path(tmp) / "page.md"
        page.write_text(text, encoding="utf-8")
        return _steps(page)


def _run_command(line: str, error: str | None, where: str) -> None:
    from piezobeam.cli.main import cli

    words = shlex.split(line, comments=True)[1:]
    args = [a for w in words for a in (sorted(glob.glob(w)) or [w] if any(c in w for c in "*?[") else [w])]
    result = CliRunner().invoke(cli, args, catch_exceptions=False)
    if error is None:
        assert result.exit_code == 0, f"{where}: `{line}` exited {result.exit_code}: {result.stderr[-2000:]}"
    else:
        assert result.exit_code in (1, 2) and result.stderr.startswith(error), \
            f"{where}: `{line}` should fail with {error!r}; exit {result.exit_code}: {result.stderr[-500:]}"


@pytest.mark.parametrize("page", PAGES_WITH_CODE, ids=lambda p: p.name)
def test_page_examples_run(page, tmp_path, monkeypatch):
    from piezobeam.system import default_system, dumps

    monkeypatch.chdir(tmp_path)
    shutil.copytree(ROOT / "examples", tmp_path / "examples")
    (tmp_path / "beam.toml").write_text(dumps(default_system()), encoding="utf-8")
    for name, text in _files(page).items():
        (tmp_path / name).write_text(text, encoding="utf-8")
    namespace: dict = {"__name__": f"docs_{page.stem}"}
    for i, (kind, code, error) in enumerate(_steps(page)):
        where = f"{page.relative_to(ROOT)}, step {i + 1}"
        if kind == "command":
            _run_command(code, error, where)
            continue
        try:
            exec(compile(code, f"{page.name}[{where}]", "exec"), namespace)
        except Exception as err:  # pragma: no cover - the message is the test's report
            pytest.fail(f"{where}: {type(err).__name__}: {err}")
    import matplotlib.pyplot as plt

    plt.close("all")
