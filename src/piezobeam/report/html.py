"""The self-contained ``report.html``: inline CSS, figures as base64 PNG, no external URL.

Every number quoted in a section's sentence is written as
``<span class="key" data-key="<step>.<key>" data-value="<repr>">text</span>`` so that it
can be traced (and tested) back to ``summary.json``.
"""

from __future__ import annotations

import base64
import html
import math
from string import Formatter

from .registry import Table

__all__ = ["render_report", "render_sentence", "format_number"]

_CSS = """
body { font-family: -apple-system, "Segoe UI", Helvetica, Arial, sans-serif; margin: 0 auto;
       max-width: 60rem; padding: 1.5rem; color: #222; line-height: 1.45; }
h1 { font-size: 1.6rem; margin-bottom: 0.2rem; }
h2 { font-size: 1.25rem; margin-top: 2.2rem; border-bottom: 1px solid #ccc; }
.paper { color: #666; font-weight: normal; font-size: 0.9rem; }
.status { display: inline-block; padding: 0 0.5em; border-radius: 0.3em; font-size: 0.85rem; }
.ok { background: #d8f0d8; color: #185c18; }
.failed { background: #f6d5d5; color: #8a1616; }
figure { margin: 1rem 0; }
figure img { max-width: 100%; height: auto; border: 1px solid #eee; }
figcaption, .files { font-size: 0.85rem; color: #555; }
table { border-collapse: collapse; margin: 0.8rem 0; font-size: 0.88rem; }
th, td { border: 1px solid #ccc; padding: 0.2rem 0.5rem; text-align: right; }
th { background: #f3f3f3; }
table.overview th:first-child, td.label { text-align: left; }
pre.error { background: #fbeeee; border-left: 4px solid #c33; padding: 0.6rem; white-space: pre-wrap; }
.key { font-weight: 600; }
"""


def format_number(value, spec: str = ".4g") -> str:
    """``value`` formatted with ``spec``; ``n/a`` for None, NaN or inf."""
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "n/a"
    if isinstance(value, (int, float)):
        return format(value + 0.0 if value == 0 else value, spec)  # no "-0"
    return html.escape(str(value))


def render_sentence(step: str, sentence: str, keys: dict, formats: dict | None = None) -> str:
    """The sentence as HTML, each ``{key}`` or ``{key:spec}`` replaced by a tagged number."""
    formats = formats or {}
    out = []
    for literal, name, spec, _conv in Formatter().parse(sentence):
        out.append(html.escape(literal))
        if name is None:
            continue
        if name not in keys:
            raise KeyError(f"step {step!r}: the sentence quotes {{{name}}}, which is not among its keys")
        value = keys[name]
        spec = spec or formats.get(name, ".4g")
        text = format_number(value, spec)
        shown = "null" if text == "n/a" else repr(float(value))
        out.append(f'<span class="key" data-key="{html.escape(step)}.{html.escape(name)}" '
                   f'data-value="{shown}">{text}</span>')
    return "".join(out)


def _table(table: Table) -> str:
    names = list(table.columns)
    rows = table.n_rows
    head = "".join(f"<th>{html.escape(n)}</th>" for n in names)
    body = []
    for i in range(rows):
        cells = []
        for n in names:
            col = list(table.columns[n])
            v = col[i] if i < len(col) else None
            v = _plain(v)
            label = ' class="label"' if isinstance(v, str) else ""
            cells.append(f"<td{label}>{format_number(v, table.fmt)}</td>")
        body.append("<tr>" + "".join(cells) + "</tr>")
    caption = f"<caption>{html.escape(table.caption)}</caption>" if table.caption else ""
    return f"<table>{caption}<thead><tr>{head}</tr></thead><tbody>{''.join(body)}</tbody></table>"


def _plain(v):
    try:
        return float(v)
    except (TypeError, ValueError):
        return v


def _figure(record) -> str:
    if record.png is None:
        return ""
    data = base64.b64encode(record.png.read_bytes()).decode("ascii")
    links = " · ".join(
        f'<a href="{html.escape(p)}">{html.escape(p)}</a>' for p in record.relative_files()
    )
    return (f'<figure><img class="figure" id="fig-{record.name}" alt="{html.escape(record.title)}" '
            f'src="data:image/png;base64,{data}"><figcaption class="files">Files: {links}</figcaption></figure>')


def _section(record) -> str:
    status = "ok" if record.ok else "failed"
    paper = f' <span class="paper">({html.escape(record.paper)})</span>' if record.paper else ""
    parts = [f'<section id="step-{record.name}" data-step="{record.name}" data-status="{status}">',
             f"<h2>{record.index}. {html.escape(record.title)}{paper} "
             f'<span class="status {status}">{status}</span></h2>']
    if record.ok:
        out = record.output
        parts.append(f"<p>{render_sentence(record.name, out.sentence, out.keys, out.key_formats)}</p>")
        parts.append(_figure(record))
        if out.show_table and out.table is not None:
            parts.append(_table(out.table))
    else:
        parts.append(f"<p>This step failed; the other steps are unaffected.</p>"
                     f'<pre class="error">{html.escape(record.error)}</pre>')
    parts.append(f'<p class="files">Computed in {record.seconds:.2f} s.</p></section>')
    return "\n".join(parts)


def _overview(records) -> str:
    rows = "".join(
        f'<tr><td style="text-align:left"><a href="#step-{r.name}">{r.index}. {html.escape(r.title)}</a></td>'
        f'<td><span class="status {"ok" if r.ok else "failed"}">{"ok" if r.ok else "failed"}</span></td>'
        f"<td>{r.seconds:.2f}</td></tr>"
        for r in records
    )
    return ('<table class="overview"><thead><tr><th>step</th><th>status</th><th>time (s)</th></tr>'
            f"</thead><tbody>{rows}</tbody></table>")


def render_report(records, system_text: str, title: str, quick: bool) -> str:
    """The whole report as one HTML document.

    Parameters
    ----------
    records : sequence of StepRecord
    system_text : str
        The resolved system as TOML (shown in the appendix).
    title : str
    quick : bool
        Whether reduced grids were used (said at the top).
    """
    n_ok = sum(r.ok for r in records)
    mode = ("reduced grids and integration lengths (<code>--quick</code>): numbers are indicative"
            if quick else "full grids")
    sections = "\n".join(_section(r) for r in records)
    return f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>{html.escape(title)}</title><style>{_CSS}</style></head>
<body>
<h1>{html.escape(title)}</h1>
<p>The study of von Wagner &amp; Hagedorn, <i>Piezo-beam systems subjected to weak electric field:
experiments and modelling of non-linearities</i>, J. Sound Vib. 256(5), 2002, recomputed for the
system below with {mode}. {n_ok} of {len(records)} steps succeeded.
Shaded regions in the figures mark steady states whose peak ceramic strain exceeds the
weak-field range: there the strain-polynomial law is extrapolated.</p>
{_overview(records)}
{sections}
<h2>Appendix: the system</h2>
<p>The resolved configuration (also <a href="system.toml">system.toml</a>), SI units.</p>
<pre>{html.escape(system_text)}</pre>
</body></html>
"""
