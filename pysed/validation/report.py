"""The validation report: ``index.html`` (figures beside the paper's and the experiments' points,
the table of checks, scene parameters, version, commit, cost per case) and ``checks.json``."""
from __future__ import annotations

import datetime as _dt
import html
import json
import math
import os
import platform


def _fmt(v) -> str:
    if v is None:
        return "n/a"
    if isinstance(v, float):
        if not math.isfinite(v):
            return "n/a"
        return f"{v:.4g}"
    return html.escape(str(v))


def _scene_rows(case, mode: str) -> list[tuple[str, str]]:
    spec = case.sweep_spec(mode)
    scene = case.base_scene(mode)
    f, b = scene.fluid, scene.bed
    rows = [("preset", f"{scene.preset} ({scene.size})"), ("density ratio s", f"{f.density_ratio:g}"),
            ("grain Reynolds number R", f"{f.galileo_number:g}"),
            ("box", f"{b.domain.length_x:g} d x {b.domain.width_y:g} d, fluid column {f.height:g} d"),
            ("bed", f"{b.thickness:g} d thick, contact {b.contact.law} (k_n = {b.contact.normal_stiffness:g} m g/d "
                    f"at Shields {f.shields:g}, the first point)"),
            ("drag / closure", f"{f.drag.law} / {f.closure.closure}, column {f.column}")]
    for key, values in (spec.get("grid") or {}).items():
        rows.append((f"swept: {key}", ", ".join(f"{v:g}" if isinstance(v, float) else str(v) for v in values)))
    for k, p in enumerate(spec.get("points") or []):
        rows.append((f"point {k}", ", ".join(f"{a} = {v}" for a, v in p.items())))
    rows.append(("run", ", ".join(f"{k} = {v}" for k, v in (spec.get("run") or {}).items())))
    if spec.get("start_from"):
        rows.append(("started from", "; ".join(f"{point} from the final state of {source}"
                                               for point, source in spec["start_from"].items())
                     + " (their clocks from 0 there; the rest from the bed)"))
    return rows


def _peak_overlaps(ds) -> list[tuple[str, float]]:
    """Each point's largest contact overlap of any step [d], where its run recorded one."""
    if ds is None or "peak_overlap" not in ds:
        return []
    out = []
    for name, status, peak in zip(ds["file"].values.ravel(), ds["status"].values.ravel(),
                                  ds["peak_overlap"].values.ravel()):
        if str(status) == "finished" and math.isfinite(float(peak)):
            out.append((os.path.splitext(os.path.basename(str(name)))[0], float(peak)))
    return out


def _git_commit() -> str:
    from ..runfile import git_commit
    return git_commit()


def write_report(output: str, mode: str, sections: list, checks: list, datasets: list) -> str:
    from .. import __version__
    os.makedirs(output, exist_ok=True)
    with open(os.path.join(output, "checks.json"), "w") as f:
        json.dump([{k: c[k] for k in ("case", "name", "quantity", "measured", "expected", "tolerance", "passed")}
                   | ({"known_deviation": c["known_deviation"]} if "known_deviation" in c else {})
                   | ({"provisional": True} if c.get("provisional") else {}) for c in checks],
                  f, indent=2)
    provisional = [c for c in checks if c.get("provisional")]
    final = [c for c in checks if not c.get("provisional")]
    passed = sum(c["passed"] for c in final)
    now = _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")
    folder_name = html.escape(os.path.basename(os.path.abspath(output)) or output)  # for the commands shown
    out = []
    w = out.append
    w("<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'><title>pysed validation report</title>")
    w("<style>body{font-family:sans-serif;max-width:1100px;margin:1em auto;padding:0 1em;color:#222}"
      "table{border-collapse:collapse;margin:.5em 0}td,th{border:1px solid #bbb;padding:3px 7px;font-size:90%;"
      "text-align:left;vertical-align:top}th{background:#eee}.pass{color:#075e00;font-weight:bold}"
      ".fail{color:#a00;font-weight:bold}.provisional{color:#8a5a00;font-style:italic}figure{margin:1em 0}img{max-width:100%;border:1px solid #ddd}"
      "figcaption{font-size:90%;color:#444}.note{background:#fff6d8;padding:.4em .7em}</style></head>")
    w("<body data-images-total='0' data-images-loaded='0'>")
    w("<h1>pysed validation report</h1>")
    w("<table id='provenance'>")
    for k, v in (("pysed version", __version__), ("git commit", _git_commit()), ("date (UTC)", now),
                 ("mode", mode + (" (small beds, short runs: a smoke test of the physics, not the science run)"
                                  if mode == "quick" else " (the paper-size science runs)")),
                 ("machine", f"{platform.node()}, {platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}")):
        w(f"<tr><th>{k}</th><td>{html.escape(str(v))}</td></tr>")
    w("</table>")
    pending = [sec["case"].name for sec in sections if sec.get("pending")]
    if pending:
        w(f"<p class='note' id='pending'>Not run yet in this mode, or stale ({len(pending)} of {len(sections)} cases, "
          f"no checks from them below): {html.escape(', '.join(pending))}. Run <code>pysed validate --{mode} -o "
          f"{folder_name}</code> (or with "
          "<code>--case NAME</code>) to add them; finished runs are kept.</p>")
    partly = [sec for sec in sections if sec.get("partial")]
    if partly:
        w(f"<p class='note' id='partial'>Partly run ({len(partly)} of {len(sections)} cases; their figures and checks "
          "are from the points finished so far, provisional, and not counted below): " + html.escape(", ".join(
              f"{sec['case'].name} ({sec['partial'][0]} of {sec['partial'][1]} points)" for sec in partly)) + ".</p>")
    from_records = [sec["case"].name for sec in sections if sec.get("from_record")]
    if from_records:
        w(f"<p class='note' id='recorded'>Analysed (partly) from the points kept in their records (runs made "
          f"earlier, perhaps on another machine; see each case's cost): {html.escape(', '.join(from_records))}.</p>")
    w(f"<p><b>{passed} of {len(final)} checks passed</b>"
      + (f" (and {len(provisional)} provisional checks of partly run cases, not counted)" if provisional else "")
      + ". Each check states the measured value, the expected value "
      "and its tolerance; the source of the expected value is the paper (Duran, Andreotti &amp; Claudin 2014), an "
      "experiment, or a law, as named.</p>")
    w("<h2>Checks</h2><table id='checks'><tr><th>case</th><th>check</th><th>measured</th><th>expected</th>"
      "<th>result</th></tr>")
    for c in checks:
        res = "<span class='pass'>passed</span>" if c["passed"] else "<span class='fail'>FAILED</span>"
        if c.get("provisional"):
            res = f"<span class='provisional'>provisional: {'passes' if c['passed'] else 'fails'} so far</span>"
        if c.get("known_deviation"):
            res += f"<br><small>known: {html.escape(c['known_deviation'])}</small>"
        w(f"<tr><td>{html.escape(c['case'])}</td><td>{html.escape(c['name'])}"
          f"{'<br><small>' + html.escape(c['source']) + '</small>' if c.get('source') else ''}</td>"
          f"<td>{_fmt(c['measured'])}</td><td>{html.escape(c['expected_text'])}</td><td>{res}</td></tr>")
    w("</table>")
    for sec in sections:
        case = sec["case"]
        w(f"<h2 id='case-{html.escape(case.name)}'>{html.escape(case.title)}</h2>")
        if sec.get("pending"):
            w(f"<p class='note'>{html.escape(sec['pending'])} ({html.escape(mode)} mode): <code>pysed validate "
              f"--{html.escape(mode)} -o {folder_name} --case "
              f"{html.escape(case.name)}</code></p>")
            continue
        if sec.get("partial"):
            done, total = sec["partial"]
            w(f"<p class='note partial'>Partly run: {done} of {total} points finished. The figures and checks below "
              f"are from those only, provisional until the case is complete: <code>pysed validate --{html.escape(mode)} "
              f"-o {folder_name} --case {html.escape(case.name)}"
              "</code> runs the rest (<code>--status</code> says where each point stands). Not finished yet: "
              + html.escape(", ".join(os.path.splitext(os.path.basename(n))[0] for n in sec["unfinished_points"]))
              + ".</p>")
        if case.reference:
            w(f"<p>{html.escape(case.reference)}</p>")
        if case.spec.get("notes"):
            w(f"<p class='note'>{html.escape(case.spec['notes'])}</p>")
        w("<table class='scene'>")
        for k, v in _scene_rows(case, mode):
            w(f"<tr><th>{html.escape(k)}</th><td>{html.escape(v)}</td></tr>")
        cost = sec["cost"]
        w(f"<tr><th>cost</th><td>{cost['points']} point(s): wall {cost['wall_seconds']:.0f} s, CPU "
          f"{_fmt(cost['cpu_seconds'])} s in all (summed over the runs, cached runs included"
          + (f"; {cost['copied_points']} of the points are the same runs as another case's, run once and copied: "
             "their cost is counted in both cases" if cost.get("copied_points") else "")
          + f"); done {cost['elapsed_this_call']:.0f} s into this call</td></tr>")
        peaks = _peak_overlaps(sec["ds"])
        if peaks:
            base = case.base_scene(mode)
            stop, smallest = base.simulation.max_overlap_fraction, base.bed.grain_size.min_diameter()
            w("<tr><th>largest overlap</th><td class='peak-overlap'>of any step, per point (Simulation.peak_overlap): "
              + html.escape(", ".join(f"{p:.3g} d ({n})" for n, p in peaks))
              + f"; a run stops at {100 * stop:g} % of the smaller grain's diameter: {stop:g} d for two mean grains, "
              f"{stop * smallest:.3g} d for the smallest ({smallest:g} d)</td></tr>")
        if sec.get("from_record"):
            w(f"<tr><th>record</th><td class='record'>{sec['from_record']} of {cost['points']} point(s) from the "
              "case's record (digests of runs made earlier, perhaps on another machine: their time series and "
              "steady-part mean profiles, re-analysed here)</td></tr>")
        w("</table>")
        if sec["error"]:
            w(f"<pre class='note'>analysis failed: {html.escape(sec['error'])}</pre>")
        if sec["failed_points"]:
            w("<p class='note'>points not finished:<br>" + "<br>".join(
                f"{html.escape(n)}: {html.escape(e)}" for n, e in sec["failed_points"]) + "</p>")
        if sec.get("soft_contact_points"):
            w("<p class='note soft-contact'>built with a SoftContactWarning (the fastest impacts of a long run, "
              "about 10 u*, would overlap past the stop; their largest overlaps are in the table above):<br>"
              + "<br>".join(f"{html.escape(os.path.splitext(os.path.basename(n))[0])}: {html.escape(m)}"
                            for n, m in sec["soft_contact_points"]) + "</p>")
        if sec.get("eroded_points"):
            w("<p class='note'>left out of the fits, the bed eroded down to its fixed bottom (a supply-limited flux, "
              "not the saturated one):<br>" + "<br>".join(
                f"{html.escape(n)}: at t = {t:.4g}" for n, t in sec["eroded_points"]) + "</p>")
        if sec.get("rest_points"):
            w("<p class='note'>transport ceased: no grain moved from the time given on, the bed came to rest, Q = 0 "
              "(below the threshold this bed sustains, or near it and died out; the threshold fits use Q &gt; 0):<br>"
              + "<br>".join(f"{html.escape(n)}: from t = {t:.4g}" for n, t in sec["rest_points"]) + "</p>")
        if sec.get("drifting_points"):
            w("<p class='note'>still drifting when the run ended (the two halves of the flux's steady part differ by "
              "more than 2 standard errors: its Q is an average over a changing state, its error bar too small):"
              "<br>"
              + "<br>".join(f"{html.escape(n)}: {d:+.1f} standard errors at t = {t:.4g}"
                            for n, d, t in sec["drifting_points"]) + "</p>")
        for path, caption in sec["figures"]:
            rel = os.path.relpath(path, output)
            w(f"<figure><img src='{html.escape(rel)}' alt='{html.escape(caption)}'><figcaption>"
              f"{html.escape(caption)}</figcaption></figure>")
        meas = sec["measured"]
        if meas:
            w("<table class='measured'><tr><th>measured quantity</th><th>value</th></tr>" + "".join(
                f"<tr><td>{html.escape(k)}</td><td>{_fmt(v)}</td></tr>" for k, v in sorted(meas.items())) + "</table>")
        if sec["datasets"]:
            w("<p>Data drawn in this case: " + "; ".join(html.escape(d.label) for d in sec["datasets"]) + ".</p>")
    w("<h2>Data sets</h2><table id='datasets'><tr><th>file</th><th>title</th><th>source</th><th>figure</th>"
      "<th>digitised</th><th>uncertainty</th><th>status</th><th>case / panel</th></tr>")
    for d in datasets:
        m = d.meta
        w(f"<tr><td>{html.escape(os.path.basename(d.path))}</td>" + "".join(
            f"<td>{html.escape(m.get(k, ''))}</td>" for k in ("title", "source", "figure", "digitised", "uncertainty",
                                                            "status")) + f"<td>{html.escape(d.case)} / "
          f"{html.escape(d.panel)}</td></tr>")
    w("</table>")
    w("<script>(function(){var imgs=document.images,n=0,b=document.body;b.dataset.imagesTotal=imgs.length;"
      "function done(){n=0;for(var i=0;i<imgs.length;i++){if(imgs[i].complete&&imgs[i].naturalWidth>0)n++;}"
      "b.dataset.imagesLoaded=n;}for(var i=0;i<imgs.length;i++){imgs[i].addEventListener('load',done);}"
      "window.addEventListener('load',done);done();})();</script>")
    w("</body></html>")
    path = os.path.join(output, "index.html")
    with open(path, "w") as f:
        f.write("\n".join(out))
    return path


__all__ = ["write_report"]
