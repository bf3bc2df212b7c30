"""The report's machinery with trivial steps: files, failure isolation, exit code, HTML keys."""

import json
import re

import numpy as np
import pytest
from click.testing import CliRunner

from piezobeam.report import Step, StepOutput, Table, run_report
from piezobeam.report.figures import new_figure
from piezobeam.report.html import render_sentence
from piezobeam.system import default_system


def _line_step(ctx):
    x = np.linspace(0.0, 1.0, 11)
    fig, ax = new_figure()
    ax.plot(x, x**2)
    return StepOutput("The square of {x:.2f} is {y:.4g}, and nothing is {z}.",
                      keys={"x": 0.5, "y": 0.25, "z": float("nan")},
                      data={"x": x, "y": x**2}, table=Table({"x": x, "y": x**2}), figure=fig)


def _failing_step(ctx):
    raise RuntimeError("injected failure")


OK = Step("line", "A parabola", _line_step)
BAD = Step("broken", "A step that fails", _failing_step)


@pytest.fixture(scope="module")
def mixed(tmp_path_factory):
    out = tmp_path_factory.mktemp("mixed")
    seen = []
    result = run_report(default_system(), out, quick=True, steps=[BAD, OK], progress=seen.append)
    return result, seen


def test_failure_is_isolated_and_reported(mixed):
    result, seen = mixed
    assert [r.name for r in seen] == ["broken", "line"]
    assert result.statuses == {"broken": "failed", "line": "ok"}
    assert result.exit_code == 1
    summary = json.loads(result.summary.read_text())
    assert summary["ok"] is False and summary["n_failed"] == 1
    assert summary["steps"]["broken"]["error"] == "RuntimeError: injected failure"
    html = result.html.read_text()
    assert "injected failure" in html
    assert 'data-step="broken" data-status="failed"' in html


def test_result_reads_as_summary_json_says(mixed):
    """The result's status, counters and per-step record against the file the report wrote."""
    from piezobeam.results import Status

    result, _ = mixed
    summary = json.loads(result.summary.read_text())
    d = result.to_dict()
    assert result.success is summary["ok"] is False and result.status is Status.NOT_CONVERGED
    assert d["status"] == "not_converged" and d["n_steps"] == summary["n_steps"] == 2
    assert d["n_failed"] == summary["n_failed"] == 1
    assert json.loads(json.dumps(d))["steps"] == summary["steps"]
    assert result.message == "1/2 steps ok; broken failed: RuntimeError: injected failure"


def test_successful_step_writes_every_file(mixed):
    result, _ = mixed
    out = result.out_dir
    for rel in ("data/line.json", "data/line.csv", "figures/line.png", "figures/line.svg",
                "system.toml", "report.html", "summary.json"):
        assert (out / rel).stat().st_size > 0, rel
    assert not (out / "data/broken.json").exists()
    data = json.loads((out / "data/line.json").read_text())
    assert data["data"]["y"][-1] == 1.0
    assert data["keys"]["z"] is None
    assert (out / "data/line.csv").read_text().splitlines()[0] == "x,y"


def test_html_is_self_contained(mixed):
    html = mixed[0].html.read_text()
    assert re.search(r'(src|href)="(https?:)?//', html) is None
    assert "<link" not in html and "<script" not in html
    assert 'src="data:image/png;base64,' in html


def test_sentence_tags_numbers():
    text = render_sentence("s", "a {v:.3f} b", {"v": 1.23456})
    assert 'data-key="s.v"' in text and ">1.235<" in text
    with pytest.raises(KeyError):
        render_sentence("s", "{missing}", {})


def test_cli_exit_code_and_terminal_message(tmp_path):
    from piezobeam.cli import report as cli_report

    res = CliRunner().invoke(cli_report.make_command([OK, BAD]),
                             ["--out", str(tmp_path), "--quick", "--no-progress"])
    assert res.exit_code == 1
    assert "injected failure" in res.output
    assert (tmp_path / "figures/line.png").exists()

    res = CliRunner().invoke(cli_report.make_command([OK]), ["--out", str(tmp_path / "ok"), "--quick"])
    assert res.exit_code == 0, res.output


def test_cli_reads_a_system_file(tmp_path):
    from dataclasses import replace

    from piezobeam.cli import report as cli_report
    from piezobeam.system import dumps, loads

    system = default_system()
    shorter = replace(system, beam=replace(system.beam, length=0.39))
    path = tmp_path / "beam.toml"
    path.write_text(dumps(shorter))
    res = CliRunner().invoke(cli_report.make_command([OK]),
                             [str(path), "--out", str(tmp_path / "out"), "--no-progress"])
    assert res.exit_code == 0, res.output
    assert loads((tmp_path / "out/system.toml").read_text()) == shorter


def test_builtin_steps_are_read_only_and_explicit():
    from piezobeam.report import STEPS, builtin_steps, step

    names = [s.name for s in builtin_steps()]
    assert names == list(STEPS) and names[:2] == ["modes", "coefficients"]
    with pytest.raises(TypeError):
        STEPS["line"] = OK  # type: ignore[index]
    assert isinstance(builtin_steps(), tuple)

    @step("extra", "An extra step", paper="nowhere")
    def extra(ctx):
        return StepOutput("Nothing.")

    assert (extra.name, extra.title, extra.paper) == ("extra", "An extra step", "nowhere")
    assert "extra" not in STEPS and [s.name for s in builtin_steps()] == names


def test_duplicate_or_foreign_steps_are_rejected(tmp_path):
    with pytest.raises(ValueError, match="'line'"):
        run_report(default_system(), tmp_path, quick=True, steps=[OK, OK])
    with pytest.raises(TypeError, match="Step"):
        run_report(default_system(), tmp_path, quick=True, steps=[_line_step])
