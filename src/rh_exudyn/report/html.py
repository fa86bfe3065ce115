"""``report.html``: one self-contained page beside a report's markdown.

The page holds, in this order:

1. the decision summary, from ``study.json`` -> ``recommendation`` and ``flags`` when the
   folder has them (a plain ``doe`` folder or an older study.json gets a note instead);
2. the interactive parts: the ride-handling trade-off front (``pareto.front``; hovering a
   point shows its settings and its predicted and simulated f_ride / f_handling) and the
   response-surface explorer (a slider per factor, a noise-level selector, every surface's
   prediction computed in the page from :meth:`rh_exudyn.study.explore.Explorer.to_dict`);
3. the markdown report (``report.md``, or ``pareto.md`` and the like) rendered by
   markdown-it-py, its PNG plots inlined.

It works offline: Plotly's script, the style sheet, the explorer's script and every image
are inlined (images as ``data:`` URIs), and a Content-Security-Policy forbids the page any
fetch (``default-src 'none'``).  Machine-readable hooks for tests: each slider is an
``<input type="range" data-factor=NAME>`` in the study file's display unit, each prediction
an element ``data-response=NAME`` whose text is the number, the noise selector
``<select data-noise>`` (option value ``""``: the study's criterion over the levels).
"""

from __future__ import annotations

import base64
import html
import json
import math
import os
from importlib import resources
from pathlib import Path

from rh_exudyn.errors import SpecError
from rh_exudyn.report.recommendation import headline_line
from rh_exudyn.study import explore

PAGE = "report.html"
#: the option value of the noise selector for the study's criterion over the levels
COMBINED = ""
CSP = ("default-src 'none'; script-src 'unsafe-inline'; style-src 'unsafe-inline'; img-src data:; "
       "font-src data:; connect-src 'none'")
_IMAGE_TYPES = {".png": "image/png", ".jpg": "image/jpeg", ".jpeg": "image/jpeg", ".svg": "image/svg+xml",
                ".gif": "image/gif"}


def _asset(name: str) -> str:
    return resources.files("rh_exudyn.report").joinpath("assets", name).read_text(encoding="utf-8")


def _e(v) -> str:
    return html.escape(str(v), quote=True)


def _script_json(data) -> str:
    """JSON for a ``<script type="application/json">`` element (no ``</script>`` inside)."""
    text = json.dumps(data, allow_nan=False, default=_json_default)
    return text.replace("<", "\\u003c").replace(">", "\\u003e").replace("&", "\\u0026")


def _json_default(obj):
    try:
        return float(obj)
    except (TypeError, ValueError):
        return str(obj)


def _num(v, digits: int = 4) -> str:
    if isinstance(v, bool) or v is None:
        return "-" if v is None else ("yes" if v else "no")
    if isinstance(v, (int, float)):
        return f"{v:.{digits}g}" if math.isfinite(v) else "n/a"
    return _e(v)


def _signed(v, digits: int = 3) -> str:
    return f"{v:+.{digits}f}" if isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) \
        else _num(v)


def _edge(setting: dict) -> str:
    """Where a recommended value sits: at its hard limit (an engineering limit, or a box bound
    the study may not leave), or on a box bound its limit lets it pass."""
    if setting.get("at_limit"):
        return "at its limit"
    if setting.get("at_bound"):
        return "on a box bound (its limit allows more)"
    return ""


def _signed_g(v, digits: int = 4) -> str:
    return f"{v:+.{digits}g}" if isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) \
        else _num(v)


def _cell(v) -> str:
    """A table cell for any JSON value (a dict of levels as 'level: value' lines)."""
    if isinstance(v, dict):
        return "<br>".join(f"{_e(k)}: {_cell(x)}" for k, x in v.items())
    if isinstance(v, list):
        return ", ".join(_cell(x) for x in v)
    return _num(v)


def _table(head, rows, numeric=()) -> str:
    th = "".join(f'<th{" class=num" if i in numeric else ""}>{_e(h)}</th>' for i, h in enumerate(head))
    body = "".join("<tr>" + "".join(f'<td{" class=num" if i in numeric else ""}>{c}</td>' for i, c in enumerate(r))
                   + "</tr>" for r in rows)
    return f"<table><thead><tr>{th}</tr></thead><tbody>{body}</tbody></table>"


# ----------------------------------------------------------------------------- decision summary


def decision_html(summary: dict | None) -> str:
    """The decision summary from study.json's ``recommendation`` and ``flags``, or a note when absent."""
    parts = ['<section id="decision"><h2>Decision summary</h2>']
    summary = summary if isinstance(summary, dict) else {}
    rec = summary.get("recommendation")
    flags = summary.get("flags")
    if not isinstance(rec, dict):
        parts.append('<p class="note" data-decision="absent">No recommendation in this folder: '
                     + ("its study.json has no <code>recommendation</code>." if summary else
                        "there is no study.json (a <code>doe</code> folder, or an analysis on one).")
                     + " Read the surfaces below and the report's optimum and confirmation runs.</p>")
        parts.append(_optimum_html(summary))
    else:
        parts.append(_recommendation_html(rec))
    if isinstance(flags, list) and flags:
        parts.append("<h3>Flags</h3>")
        for fl in flags:
            if not isinstance(fl, dict):
                continue
            extra = []
            if fl.get("factors"):
                extra.append("factors: " + _cell(fl["factors"]))
            if fl.get("metrics"):
                extra.append("metrics: " + _cell(fl["metrics"]))
            if isinstance(fl.get("figures"), dict) and fl["figures"]:
                extra.append(_cell(fl["figures"]).replace("<br>", "; "))
            kind = f"<strong>{_e(fl.get('kind', 'flag'))}</strong>: "
            parts.append(f'<div class="flag" data-flag="{_e(fl.get("kind", ""))}">{kind}{_e(fl.get("sentence", ""))}'
                         + (f'<br><span class="muted">{"; ".join(extra)}</span>' if extra else "") + "</div>")
    elif isinstance(flags, list):
        parts.append("<p>No flags.</p>")
    parts.append("</section>")
    return "\n".join(parts)


def _optimum_html(summary: dict) -> str:
    """Without a recommendation: the study's refined (else surface) optimum, as study.json records it."""
    ref = summary.get("refinement") if isinstance(summary.get("refinement"), dict) else {}
    best = ref.get("best") if isinstance(ref.get("best"), dict) else None
    natural = ref.get("natural") if best is not None else None
    what = "refined optimum (simulated)"
    if not isinstance(natural, dict):
        opt = summary.get("optimum") if isinstance(summary.get("optimum"), dict) else {}
        natural, what = opt.get("natural"), "surface optimum (predicted)"
    if not isinstance(natural, dict) or not natural:
        return ""
    rows = [[_e(k), _num(v)] for k, v in natural.items()]
    return (f"<p>The study's {what}, in the study file's units (no decision taken on it here):</p>"
            + _table(["factor", "value"], rows, numeric=(1,)))


def _recommendation_html(rec: dict) -> str:
    out = ['<div data-decision="recommendation">']
    obj = rec.get("objective") if isinstance(rec.get("objective"), dict) else {}
    try:  # the one setup to release, as report.md's headline says it
        out.append(f'<p class="headline"><strong>{_e(headline_line(rec))}</strong></p>')
    except (KeyError, TypeError, ValueError, AttributeError, IndexError):  # a partial study.json: no headline
        pass
    if obj.get("sentence"):
        out.append(f"<p>{_e(obj['sentence'])}</p>")
    stage = rec.get("stage")
    out.append(f"<p>Recommended design{f' (from the {_e(stage)} stage)' if stage else ''}"
               + (f": {_e(rec['why'])}" if rec.get("why") else "") + "</p>")
    settings = rec.get("settings")
    if isinstance(settings, list) and settings:
        rows = []
        for s in settings:
            if not isinstance(s, dict):
                continue
            unit = s.get("unit") or ""
            pct = s.get("change_percent")
            rows.append([_e(s.get("factor", "")), _e(s.get("label", "")), f"{_num(s.get('value'))} {_e(unit)}",
                         f"{_num(s.get('baseline'))} {_e(unit)}",
                         _signed_g(s.get("change")) + (f" ({_signed(pct, 1)} %)" if isinstance(pct, (int, float))
                                                         else ""),
                         _edge(s)])
        out.append(_table(["factor", "", "recommended", "the car", "change", ""], rows, numeric=(2, 3, 4)))
    if obj:
        rows = []
        base, recv = obj.get("baseline"), obj.get("recommendation")
        if isinstance(base, dict) and isinstance(recv, dict):
            for key in base:
                label = f"{obj.get('criterion') or 'combined'}" if key == "value" else key
                rows.append([_e(label), _num(base.get(key)), _num(recv.get(key))])
        if rows:
            out.append(f"<h3>{_e(obj.get('response', 'objective'))}</h3>")
            out.append(_table(["noise level", "the car", "recommended"], rows, numeric=(1, 2)))
        bits = []
        if obj.get("gain") is not None:
            bits.append(f"gain {_signed(obj.get('gain'))}" + (f" ({_signed(obj.get('gain_percent'), 1)} %)"
                                                              if obj.get("gain_percent") is not None else ""))
        if obj.get("predicted_gain") is not None:
            bits.append(f"predicted gain {_signed(obj.get('predicted_gain'))}")
        iv = obj.get("interval")
        if isinstance(iv, dict) and iv.get("low") is not None:
            bits.append(f"interval {_num(iv.get('low'))} .. {_num(iv.get('high'))} ({_num(iv.get('level'))}, "
                        f"{_e(iv.get('method', ''))})")
        if bits:
            out.append("<p>" + "; ".join(bits) + "</p>")
    metrics = rec.get("metrics")
    if isinstance(metrics, list) and metrics:
        rows = []
        for m in metrics:
            if not isinstance(m, dict):
                continue
            per = m.get("per_noise") if isinstance(m.get("per_noise"), dict) else {}
            for lv, v in per.items():
                v = v if isinstance(v, dict) else {}
                rows.append([_e(m.get("label") or m.get("name", "")), _e(m.get("unit") or ""), _e(m.get("better", "")),
                             _e(lv), _num(v.get("baseline")), _num(v.get("recommendation")),
                             _signed_g(v.get("change")) + (f" ({_signed(v.get('change_percent'), 1)} %)"
                                                            if v.get("change_percent") is not None else ""),
                             _e(v.get("verdict", ""))])
        out.append("<h3>Metrics</h3>")
        out.append(_table(["metric", "unit", "better", "noise level", "the car", "recommended", "change", ""],
                          rows, numeric=(4, 5, 6)))
    gives = rec.get("gives_up")
    if isinstance(gives, list) and gives:
        out.append("<h3>What it gives up</h3><ul>" + "".join(f"<li>{_e(g)}</li>" for g in gives) + "</ul>")
    cands = rec.get("candidates")
    if isinstance(cands, list) and cands:
        rows = [[_e(c.get("stage", "")), _cell(c.get("natural")), _cell(c.get("simulated")), _cell(c.get("predicted")),
                 "chosen" if c.get("chosen") else _e(c.get("why_not") or "")] for c in cands if isinstance(c, dict)]
        out.append("<h3>Candidates</h3>")
        out.append(_table(["stage", "settings", "simulated", "predicted", ""], rows))
    out.append("</div>")
    return "\n".join(out)


# ------------------------------------------------------------------------------ trade-off front


def _factor_info(ex: explore.Explorer | None, summary: dict | None) -> dict[str, tuple[str, str]]:
    """Factor -> (label, unit), from the explorer or study.json's recommendation settings."""
    if ex is not None:
        return {f.name: (f.label, f.unit) for f in ex.factors}
    info = {}
    rec = (summary or {}).get("recommendation")
    for s in (rec.get("settings") or []) if isinstance(rec, dict) else []:
        if isinstance(s, dict) and "factor" in s:
            info[str(s["factor"])] = (str(s.get("label") or ""), str(s.get("unit") or ""))
    return info


def front_figure(front: list, info: dict, anchors: dict | None = None) -> dict:
    """The Plotly figure (as a dict) of the front: predicted points, their simulated confirmations, anchors."""
    import plotly.graph_objects as go

    def settings(p):
        lines = []
        for name, value in (p.get("natural") or {}).items():
            label, unit = info.get(name, ("", ""))
            lines.append(f"{_e(name)}{f' {_e(label)}' if label else ''}: {_num(value)} {_e(unit)}".rstrip())
        return lines

    def fig_text(p):
        lines = settings(p)
        lines.append(f"predicted f_ride {_num(p.get('f_ride'))}, f_handling {_num(p.get('f_handling'))}")
        c = p.get("confirmed")
        if isinstance(c, dict):
            lines.append(f"simulated f_ride {_num(c.get('f_ride'))}, f_handling {_num(c.get('f_handling'))}")
        if p.get("weight_ride") is not None:
            lines.append(f"weight on ride {_num(p.get('weight_ride'), 3)}")
        return "<br>".join(lines)

    pts = [p for p in front if isinstance(p, dict)]
    texts = [fig_text(p) for p in pts]
    fig = go.Figure()
    fig.add_trace(go.Scatter(x=[p.get("f_ride") for p in pts], y=[p.get("f_handling") for p in pts],
                             mode="lines+markers", name="front (surfaces)", text=texts,
                             hovertemplate="%{text}<extra></extra>", marker={"size": 9}))
    conf = [(p, t) for p, t in zip(pts, texts) if isinstance(p.get("confirmed"), dict)
            and p["confirmed"].get("f_ride") is not None and p["confirmed"].get("f_handling") is not None]
    if conf:
        fig.add_trace(go.Scatter(x=[p["confirmed"]["f_ride"] for p, _ in conf],
                                 y=[p["confirmed"]["f_handling"] for p, _ in conf], mode="markers",
                                 name="simulated", text=[t for _, t in conf],
                                 hovertemplate="%{text}<extra></extra>",
                                 marker={"size": 11, "symbol": "diamond"}))
    for label, a in (anchors or {}).items():
        if isinstance(a, dict) and a.get("f_ride") is not None and a.get("f_handling") is not None:
            fig.add_trace(go.Scatter(x=[a["f_ride"]], y=[a["f_handling"]], mode="markers", name=f"{label} (simulated)",
                                     text=[f"{_e(label)}: simulated f_ride {_num(a['f_ride'])}, f_handling "
                                           f"{_num(a['f_handling'])}"],
                                     hovertemplate="%{text}<extra></extra>", marker={"size": 12, "symbol": "x"}))
    fig.update_layout(xaxis_title="f_ride (mean over the noise levels)",
                      yaxis_title="f_handling (mean over the noise levels)", hovermode="closest",
                      margin={"l": 60, "r": 20, "t": 30, "b": 50}, legend={"orientation": "h"})
    return json.loads(fig.to_json())


def front_html(front, info, anchors=None) -> str:
    if not isinstance(front, list) or not front:
        return ""
    fig = front_figure(front, info, anchors)
    return ('<section id="front"><h2>Trade-off front</h2>'
            "<p>Designs no other design beats on both f_ride and f_handling, on the surfaces; hover a point for "
            "its settings, the surfaces' prediction and, where it was simulated, the simulation.</p>"
            '<div id="front-plot"></div>'
            f'<script type="application/json" id="front-figure">{_script_json(fig)}</script></section>')


_FRONT_JS = """(function () {
  var node = document.getElementById("front-figure");
  if (!node) { return; }
  var fig = JSON.parse(node.textContent);
  Plotly.newPlot("front-plot", fig.data, fig.layout, {displaylogo: false, responsive: true});
})();"""


# ------------------------------------------------------------------------------------ explorer


def explorer_html(ex: explore.Explorer | None, why_not: str | None = None) -> str:
    if ex is None:
        return ('<section id="explorer"><h2>Response-surface explorer</h2>'
                f'<p class="note">No explorer: {_e(why_not or "no results folder")}.</p></section>')
    base_disp = {}
    for f in ex.factors:
        c = ex.baseline_coded.get(f.name, 0.0)
        base_disp[f.name] = f.display(min(max(c, f.coded_low), f.coded_high))
    sliders = []
    for f in ex.factors:
        unit = f" {_e(f.unit)}" if f.unit else ""
        sliders.append(
            f'<div class="slider"><label for="slider-{_e(f.name)}">{_e(f.name)}'
            f'{f" &ndash; {_e(f.label)}" if f.label else ""}: <output data-factor-value="{_e(f.name)}"></output></label>'
            f'<input type="range" id="slider-{_e(f.name)}" data-factor="{_e(f.name)}" min="{f.low!r}" '
            f'max="{f.high!r}" step="any" value="{base_disp[f.name]!r}">'
            f'<div class="range">{_num(f.low)} .. {_num(f.high)}{unit} (fitted range)</div></div>')
    options = [f'<option value="{COMBINED}">{_e(explore.combination_label(ex.criterion, ex.k))}</option>']
    options += [f'<option value="{_e(n)}">{_e(n)}</option>' for n, _ in ex.noise_levels]
    rows = []
    for r, s in ex.surfaces.items():
        r2 = f"{round(s.r2, 4) + 0.0:.4f}" if math.isfinite(s.r2) else "n/a"
        main = " (the study's objective)" if r == ex.objective else ""
        rows.append(f'<tr><td>{_e(r)}{main}</td><td class="num" data-response="{_e(r)}"></td>'
                    f'<td class="num">{r2}</td></tr>')
    skipped = "".join(f"<li>{_e(r)}: {_e(why)}</li>" for r, why in ex.skipped.items())
    rec_button = ('<button type="button" data-set="recommendation">recommendation</button>'
                  if ex.recommendation_coded is not None else
                  '<button type="button" data-set="recommendation" disabled '
                  'title="study.json has no recommendation">recommendation</button>')
    base_src = ("study.json's baseline" if ex.baseline_source == "study.json" else "the vehicle file")
    return (
        '<section id="explorer"><h2>Response-surface explorer</h2>'
        f"<p>Every surface refitted from results.csv as the study fits {_e(ex.objective)} (backward elimination), "
        "evaluated in this page at the sliders' values (the study file's units) and the chosen noise level. "
        f"Sliders span the range the surfaces were fitted on. The car's values come from {base_src}. The same "
        f"numbers: <code>rh-exudyn predict RESULTS_DIR --set {_e(ex.factors[0].name)}=VALUE ...</code>.</p>"
        '<div class="explorer"><div>'
        + "".join(sliders)
        + '<div class="controls">'
        f'<label>noise level ({_e(ex.noise_name)}): <select data-noise>{"".join(options)}</select></label><br>'
        f'{rec_button}<button type="button" data-set="baseline">baseline (the car)</button></div>'
        '<p class="note" id="clamp-note" hidden></p>'
        "</div><div>"
        "<table><thead><tr><th>response</th><th class=num>predicted</th><th class=num>R&sup2;</th></tr></thead>"
        f"<tbody>{''.join(rows)}</tbody></table>"
        + (f"<p>No surface:</p><ul>{skipped}</ul>" if skipped else "")
        + "</div></div>"
        f'<script type="application/json" id="explorer-model">{_script_json(ex.to_dict())}</script></section>')


# ------------------------------------------------------------------------------------ markdown


def markdown_html(text: str, folder: Path) -> str:
    """``text`` rendered by markdown-it-py (CommonMark and tables, raw HTML off), every local image
    inlined as a data: URI and every remote one replaced by its alt text."""
    from markdown_it import MarkdownIt

    md = MarkdownIt("commonmark", {"html": False}).enable("table")
    tokens = md.parse(text)
    for tok in tokens:
        for child in tok.children or ():
            if child.type != "image":
                continue
            src = str(child.attrGet("src") or "")
            data = _data_uri(folder, src)
            if data is None:
                alt = "".join(c.content for c in child.children or ()) or src
                child.type, child.tag, child.content, child.children = "text", "", f"[image not inlined: {alt}]", None
                child.attrs = {}
            else:
                child.attrSet("src", data)
    return md.renderer.render(tokens, md.options, {})


def _data_uri(folder: Path, src: str) -> str | None:
    if not src or "://" in src or src.startswith(("data:", "/", "\\")):
        return src if src.startswith("data:image/") else None
    path = (folder / src)
    kind = _IMAGE_TYPES.get(path.suffix.lower())
    if kind is None or not path.is_file():
        return None
    return f"data:{kind};base64," + base64.b64encode(path.read_bytes()).decode("ascii")


# ---------------------------------------------------------------------------------------- page


def page(*, title: str, summary: dict | None, explorer: explore.Explorer | None, markdown: str, folder: Path,
         front: list | None = None, anchors: dict | None = None, explorer_why_not: str | None = None) -> str:
    """The whole page as text."""
    info = _factor_info(explorer, summary)
    front_part = front_html(front, info, anchors)
    body = [f"<h1>{_e(title)}</h1>",
            '<nav><a href="#decision">decision</a>' + ('<a href="#front">trade-off front</a>' if front_part else "")
            + '<a href="#explorer">explorer</a><a href="#report">report</a></nav>',
            decision_html(summary), front_part, explorer_html(explorer, explorer_why_not),
            '<section id="report"><h2>Report</h2>', markdown_html(markdown, folder) if markdown.strip() else
            "<p class=note>No markdown report in this folder.</p>", "</section>"]
    from plotly.offline import get_plotlyjs

    # Plotly (4.8 MB) only where there is a plot to draw
    scripts = [get_plotlyjs() if front_part else "", _FRONT_JS if front_part else "",
               _asset("explorer.js") if explorer else ""]
    return ("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
            f'<meta http-equiv="Content-Security-Policy" content="{CSP}">'
            '<meta name="viewport" content="width=device-width, initial-scale=1">'
            f"<title>{_e(title)}</title><style>{_asset('page.css')}</style></head><body>\n"
            + "\n".join(b for b in body if b)
            + "\n" + "\n".join(f"<script>{s}</script>" for s in scripts if s) + "\n</body></html>\n")


def write_report(folder, *, markdown_file: str = "report.md", results_dir=None, summary: dict | None = None,
                 front: list | None = None, anchors: dict | None = None, loaded=None, title: str | None = None,
                 explorer: explore.Explorer | None = None) -> Path:
    """Write ``folder/report.html`` beside ``folder/markdown_file``.

    ``results_dir``: the results folder whose surfaces the explorer shows (default ``folder``);
    ``summary``: the study.json object (default: the results folder's study.json, if any);
    ``front`` / ``anchors``: the trade-off front's points (default ``summary["pareto"]``);
    ``loaded``: the (study, context) of the results folder, when the caller has it.
    An explorer that cannot be built (no usable results folder) leaves a note on the page.
    """
    folder = Path(folder)
    results_dir = folder if results_dir is None else Path(results_dir)
    if summary is None:
        summary = explore.study_json(results_dir)
    pareto = (summary or {}).get("pareto") if isinstance(summary, dict) else None
    if front is None and isinstance(pareto, dict):
        front, anchors = pareto.get("front"), pareto.get("anchors") if anchors is None else anchors
    why_not = None
    if explorer is None:
        try:
            explorer = explore.from_folder(results_dir, loaded=loaded)
        except SpecError as exc:
            why_not = str(exc)
    md_path = folder / markdown_file
    markdown = md_path.read_text(encoding="utf-8") if md_path.is_file() else ""
    name = explorer.study if explorer is not None else (summary or {}).get("study", "")
    text = page(title=title or (f"rh-exudyn: {name}" if name else "rh-exudyn report"), summary=summary,
                explorer=explorer, markdown=markdown, folder=folder, front=front, anchors=anchors,
                explorer_why_not=why_not)
    target = folder / PAGE
    tmp = folder / f".{PAGE}.tmp"
    tmp.write_text(text, encoding="utf-8")
    os.replace(tmp, target)
    return target
