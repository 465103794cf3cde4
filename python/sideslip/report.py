"""Self-contained HTML reports (no network): one drive, or a fleet.

    python3 -m sideslip.report drive --vehicle V --dataset DIR [--estimator fgls ...] --output page.html
    python3 -m sideslip.report drive --vehicle V --log can.log --dbc D [--truth DIR] --output page.html
    python3 -m sideslip.report fleet --summary summary.csv.jsonl [--pages DIR] --output index.html

A drive page shows beta against the reference with the 2-sigma band, the status flags
along the time axis, the inputs and the error distribution; a fleet page the
distribution of per-log RMSE and a table linking to the per-log pages (written by
``python3 -m sideslip.fleet --report-dir``). The data are embedded as JSON and drawn as
SVG by inline JavaScript; when every plot is drawn the page sets
``<body data-report-ready="1" data-plots="N">`` and each plot's ``data-points``
(what the headless-browser test checks). See docs/report.md.
"""

from __future__ import annotations

import argparse
import html
import json
import math
import os
import sys
from typing import Any, Dict, List, Optional

import numpy as np
import pandas as pd

from ._args import count
from ._files import write_text_atomically

_MAX_POINTS = 5000

_STYLE = """
body{font-family:system-ui,sans-serif;margin:24px;color:#222;max-width:1100px}
h1{font-size:20px;margin:0 0 4px} h2{font-size:16px;margin:22px 0 6px}
.meta{color:#555;font-size:13px} .plot{border:1px solid #ddd;margin:6px 0;background:#fff}
table{border-collapse:collapse;font-size:13px} td,th{border:1px solid #ddd;padding:3px 8px;text-align:right}
th{background:#f3f3f3} td.l,th.l{text-align:left} .err{color:#b00}
.legend span{display:inline-block;margin-right:14px;font-size:12px}
.sw{display:inline-block;width:18px;height:3px;vertical-align:middle;margin-right:4px}
"""

# Draws every <div class="plot" data-spec="..."> as SVG from the embedded data.
_SCRIPT = r"""
(function(){
const D = JSON.parse(document.getElementById('report-data').textContent);
const NS = 'http://www.w3.org/2000/svg';
function el(tag, attrs, parent){const e=document.createElementNS(NS,tag);
  for(const k in attrs) e.setAttribute(k, attrs[k]); if(parent) parent.appendChild(e); return e;}
function nice(lo, hi, n){const span=hi-lo||1; const step0=span/n; const mag=Math.pow(10,Math.floor(Math.log10(step0)));
  const step=[1,2,5,10].map(m=>m*mag).find(s=>s>=step0); const out=[];
  for(let v=Math.ceil(lo/step)*step; v<=hi+1e-12; v+=step) out.push(+v.toPrecision(12)); return out;}
function frame(div, W, H, xr, yr, xlabel, ylabel, noY){
  const m={l:60,r:12,t:10,b:34}; const svg=el('svg',{width:W,height:H,viewBox:`0 0 ${W} ${H}`},div);
  const X=x=>m.l+(x-xr[0])/(xr[1]-xr[0]||1)*(W-m.l-m.r), Y=y=>H-m.b-(y-yr[0])/(yr[1]-yr[0]||1)*(H-m.t-m.b);
  for(const t of nice(xr[0],xr[1],8)){el('line',{x1:X(t),x2:X(t),y1:m.t,y2:H-m.b,stroke:'#eee'},svg);
    el('text',{x:X(t),y:H-m.b+14,'font-size':11,'text-anchor':'middle'},svg).textContent=t;}
  for(const t of (noY?[]:nice(yr[0],yr[1],5))){el('line',{x1:m.l,x2:W-m.r,y1:Y(t),y2:Y(t),stroke:'#eee'},svg);
    el('text',{x:m.l-4,y:Y(t)+4,'font-size':11,'text-anchor':'end'},svg).textContent=t;}
  el('rect',{x:m.l,y:m.t,width:W-m.l-m.r,height:H-m.t-m.b,fill:'none',stroke:'#999'},svg);
  el('text',{x:(W+m.l)/2,y:H-4,'font-size':12,'text-anchor':'middle'},svg).textContent=xlabel;
  el('text',{x:12,y:(H-m.b)/2,'font-size':12,'text-anchor':'middle',transform:`rotate(-90 12 ${(H-m.b)/2})`},svg).textContent=ylabel;
  return {svg,X,Y};}
function range(arrs){let lo=Infinity,hi=-Infinity; for(const a of arrs) for(const v of a) if(Number.isFinite(v)){if(v<lo)lo=v; if(v>hi)hi=v;}
  if(!Number.isFinite(lo)){lo=0;hi=1;} if(lo===hi){lo-=1;hi+=1;} const p=(hi-lo)*0.05; return [lo-p,hi+p];}
function path(t, y, X, Y){let s='', pen=false; for(let i=0;i<t.length;i++){ if(!Number.isFinite(y[i])){pen=false;continue;}
  s+=(pen?'L':'M')+X(t[i]).toFixed(1)+' '+Y(y[i]).toFixed(2); pen=true;} return s;}
const draw = {
 lines(div, s){ const W=div.clientWidth||1000, H=s.height||260; const t=D[s.x];
  const ys=s.series.map(q=>D[q.y]); const extra=s.band?[D[s.band[0]],D[s.band[1]]]:[];
  const f=frame(div,W,H,range([t]),range(ys.concat(extra)),s.xlabel,s.ylabel); let n=0;
  if(s.band){const lo=D[s.band[0]],hi=D[s.band[1]]; let p='';
    for(let i=0;i<t.length;i++) p+=(i?'L':'M')+f.X(t[i]).toFixed(1)+' '+f.Y(hi[i]).toFixed(2);
    for(let i=t.length-1;i>=0;i--) p+='L'+f.X(t[i]).toFixed(1)+' '+f.Y(lo[i]).toFixed(2);
    el('path',{d:p+'Z',fill:s.bandColor||'#9ecae1',opacity:0.45,stroke:'none'},f.svg); n+=t.length;}
  s.series.forEach((q,k)=>{el('path',{d:path(t,ys[k],f.X,f.Y),fill:'none',stroke:q.color,'stroke-width':q.width||1.2},f.svg);
    n+=ys[k].filter(Number.isFinite).length;}); return n;},
 flags(div, s){ const W=div.clientWidth||1000; const rows=s.flags; const H=36+22*Math.max(rows.length,1);
  const t=D[s.x]; const f=frame(div,W,H,range([t]),[0,Math.max(rows.length,1)],s.xlabel,'',true); let n=0;
  rows.forEach((r,k)=>{ const yTop=f.Y(k+0.9), yBot=f.Y(k+0.1);
    el('text',{x:f.X(t[0])+4,y:(yTop+yBot)/2+4,'font-size':11,fill:'#333'},f.svg).textContent=r.name+' ('+r.count+')';
    for(const seg of r.segments){ el('rect',{x:f.X(seg[0]),y:yTop,width:Math.max(1,f.X(seg[1])-f.X(seg[0])),height:yBot-yTop,fill:r.color,opacity:0.7},f.svg); n++; }});
  if(!rows.length){ el('text',{x:W/2,y:H/2,'text-anchor':'middle','font-size':12},f.svg).textContent='no flag set in any sample'; n=1; }
  return n;},
 hist(div, s){ const W=div.clientWidth||1000, H=s.height||240; const edges=D[s.edges], c=D[s.counts];
  if(!c.length) return 0; const f=frame(div,W,H,[edges[0],edges[edges.length-1]],[0,Math.max(...c)*1.08],s.xlabel,s.ylabel);
  let n=0; c.forEach((k,i)=>{ n+=k; el('rect',{x:f.X(edges[i])+0.5,y:f.Y(k),width:Math.max(1,f.X(edges[i+1])-f.X(edges[i])-1),
    height:f.Y(0)-f.Y(k),fill:s.color||'#4575b4'},f.svg); });
  if(s.rug){ // one mark per log under the axis, linking to its page
    for(const r of D[s.rug]){ const a=r.href?el('a',{href:r.href},f.svg):f.svg;
      const m=el('circle',{cx:f.X(r.x),cy:f.Y(0)-5,r:4,fill:'#000',opacity:0.55},a);
      el('title',{},m).textContent=r.label+': '+r.x.toFixed(4); } }
  return n;}
};
let plots=0;
for(const div of document.querySelectorAll('div.plot')){
  const spec=JSON.parse(div.dataset.spec); const n=draw[spec.kind](div, spec);
  div.dataset.points=String(n); if(n>0) plots++; }
document.body.dataset.plots=String(plots);
document.body.dataset.reportReady = plots===document.querySelectorAll('div.plot').length ? '1' : 'missing-data';
})();
"""

_FLAG_COLORS = ["#d73027", "#fc8d59", "#fee090", "#91bfdb", "#4575b4", "#762a83", "#1b7837",
                "#999999", "#000000", "#e7298a", "#66a61e"]


def _decimate(n: int) -> np.ndarray:
    if n <= _MAX_POINTS:
        return np.arange(n)
    return np.unique(np.linspace(0, n - 1, _MAX_POINTS).round().astype(int))


def _clean(a: Any) -> List[Optional[float]]:
    return [None if not math.isfinite(x) else round(float(x), 7) for x in np.asarray(a, float)]


def _histogram(x: np.ndarray, bins: int):
    x = x[np.isfinite(x)]
    if x.size == 0:
        return [0.0, 1.0], []
    lo, hi = float(x.min()), float(x.max())
    if hi <= lo:
        lo, hi = lo - 0.5, hi + 0.5
    counts, edges = np.histogram(x, bins=bins, range=(lo, hi))
    return [round(float(e), 7) for e in edges], [int(c) for c in counts]


def _segments(t: np.ndarray, on: np.ndarray, dt: float) -> List[List[float]]:
    segs, start = [], None
    for i, v in enumerate(on):
        if v and start is None:
            start = t[i]
        if not v and start is not None:
            segs.append([float(start), float(t[i])])
            start = None
    if start is not None:
        segs.append([float(start), float(t[-1] + dt)])
    return segs


def _page(title: str, meta: str, body: str, data: Dict[str, Any]) -> str:
    payload = json.dumps(data, separators=(",", ":"), allow_nan=False).replace("</", "<\\/")
    return (
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
        f"<title>{html.escape(title)}</title><style>{_STYLE}</style></head>\n"
        f"<body data-report-ready=\"0\"><h1>{html.escape(title)}</h1>"
        f"<div class=\"meta\">{meta}</div>\n{body}\n"
        f"<script type=\"application/json\" id=\"report-data\">{payload}</script>\n"
        f"<script>{_SCRIPT}</script></body></html>\n"
    )


def _plot(spec: Dict[str, Any]) -> str:
    return f"<div class=\"plot\" data-spec=\"{html.escape(json.dumps(spec))}\"></div>"


def drive_page(est: pd.DataFrame, inputs: Optional[pd.DataFrame] = None, *,
               title: str = "sideslip drive report") -> str:
    """HTML of one drive: ``est`` is an :func:`sideslip.estimate` DataFrame (with
    beta_true_rad for the reference and error panels), ``inputs`` the drive's inputs
    (:func:`sideslip.load_dataset` / :func:`sideslip.read_log`; same length or its own
    time axis)."""
    import sideslip

    idx = _decimate(len(est))
    t = est["t_s"].to_numpy()[idx]
    beta = np.degrees(est["beta_rad"].to_numpy())
    sig = np.degrees(est["beta_sigma_rad"].to_numpy())
    data: Dict[str, Any] = {
        "t": _clean(t), "beta": _clean(beta[idx]),
        "lo": _clean((beta - 2 * sig)[idx]), "hi": _clean((beta + 2 * sig)[idx]),
    }
    series = [{"y": "beta", "color": "#08519c", "width": 1.4}]
    legend = ["<span><i class=sw style='background:#08519c'></i>beta estimate</span>",
              "<span><i class=sw style='background:#9ecae1;height:8px'></i>±2σ band</span>"]
    stats = ""
    has_ref = "beta_true_rad" in est
    if has_ref:
        ref = np.degrees(est["beta_true_rad"].to_numpy())
        data["ref"] = _clean(ref[idx])
        series.append({"y": "ref", "color": "#e6550d", "width": 1.1})
        legend.append("<span><i class=sw style='background:#e6550d'></i>reference</span>")
        err = beta - ref
        data["err_edges"], data["err_counts"] = _histogram(err, 50)
        rmse = float(np.sqrt(np.mean(err ** 2)))
        in2 = float(np.mean(np.abs(err) <= 2 * sig)) * 100
        stats = (f"β RMSE {rmse:.4f}°, mean {np.mean(err):+.4f}°, max |e| "
                 f"{np.max(np.abs(err)):.4f}°, within ±2σ {in2:.1f} % of samples")
    body = ["<h2>Sideslip angle β (deg)</h2>",
            f"<div class=legend>{''.join(legend)}</div>",
            _plot({"kind": "lines", "x": "t", "series": series, "band": ["lo", "hi"],
                   "xlabel": "t (s)", "ylabel": "β (deg)", "height": 300})]
    flags = []
    tt = est["t_s"].to_numpy()
    dt = float(np.median(np.diff(tt))) if len(tt) > 1 else 0.01
    for k, name in enumerate(sideslip.STATUS_FLAGS):
        on = est[name].to_numpy()
        if on.any():
            flags.append({"name": name, "count": int(on.sum()),
                          "segments": _segments(tt, on, dt), "color": _FLAG_COLORS[k]})
    body += ["<h2>Status flags along time</h2>",
             _plot({"kind": "flags", "x": "t", "flags": flags, "xlabel": "t (s)"})]
    if inputs is not None and len(inputs):
        ii = _decimate(len(inputs))
        data["ti"] = _clean(inputs["t_s"].to_numpy()[ii])
        chans = [("speed_mps", "u (m/s)", 1.0), ("steering_angle_rad", "δ road-wheel (deg)",
                                                 180 / math.pi),
                 ("yaw_rate_radps", "r (deg/s)", 180 / math.pi),
                 ("lateral_accel_mps2", "a_y (m/s²)", 1.0)]
        body.append("<h2>Inputs</h2>")
        for col, label, scale in chans:
            data[col] = _clean(inputs[col].to_numpy()[ii] * scale)
            body.append(_plot({"kind": "lines", "x": "ti", "series": [{"y": col,
                                                                        "color": "#31a354"}],
                               "xlabel": "t (s)", "ylabel": label, "height": 150}))
    if has_ref:
        body += ["<h2>Error distribution β̂ − β (deg)</h2>",
                 _plot({"kind": "hist", "edges": "err_edges", "counts": "err_counts",
                        "xlabel": "error (deg)", "ylabel": "samples"})]
    meta = html.escape(f"{len(est)} samples, {tt[-1] - tt[0]:.2f} s. ") + html.escape(stats)
    return _page(title, meta, "\n".join(body), data)


def fleet_page(records: List[Dict[str, Any]], *, title: str = "sideslip fleet report") -> str:
    """HTML of a fleet run: per-log RMSE distribution and a table linking to each log's
    page (the record's ``report`` file name, relative to this page)."""
    rmse = [r.get("beta_rmse_deg") for r in records]
    vals = [x for x in rmse if isinstance(x, (int, float)) and math.isfinite(x)]
    ok = sum(1 for r in records if r.get("status") == "ok")
    logs = [str(r["log"]).rstrip("/") for r in records]
    base = os.path.commonpath(logs) if len(logs) > 1 else os.path.dirname(logs[0]) if logs else ""
    if base in logs:
        base = os.path.dirname(base)
    rows = []
    for r in sorted(records, key=lambda r: (r.get("status") == "ok",
                                            -(r.get("beta_rmse_deg") or 0.0))):
        name = html.escape(os.path.relpath(str(r["log"]).rstrip("/"), base) if base else r["log"])
        link = f"<a href=\"{html.escape(r['report'])}\">{name}</a>" if r.get("report") else name
        x = r.get("beta_rmse_deg")
        rm = f"{x:.4f}" if isinstance(x, float) and math.isfinite(x) else ""
        rows.append(
            f"<tr><td class=l>{link}</td><td class=l{' err' if r.get('status') != 'ok' else ''}>"
            f"{html.escape(str(r.get('status')))} {html.escape(str(r.get('error') or ''))}</td>"
            f"<td>{r.get('samples', '')}</td><td>{rm}</td><td>{r.get('rejected_frames', '')}</td>"
            f"<td>{r.get('valid_samples', '')}</td></tr>")
    med = f", median RMSE {np.median(vals):.4f}°" if vals else ""
    meta = html.escape(f"{len(records)} logs under {base or '.'}: {ok} ok, "
                       f"{len(records) - ok} failed{med}")
    rug = [{"x": round(float(r["beta_rmse_deg"]), 7), "href": r.get("report") or "",
            "label": os.path.relpath(str(r["log"]), base) if base else str(r["log"])}
           for r in records if isinstance(r.get("beta_rmse_deg"), (int, float))
           and math.isfinite(r["beta_rmse_deg"])]
    body = ["<h2>Per-log β RMSE (deg)</h2>",
            _plot({"kind": "hist", "edges": "rmse_edges", "counts": "rmse_counts",
                   "xlabel": "β RMSE (deg) — one dot per log, linked to its page", "ylabel": "logs",
                   "color": "#756bb1", "rug": "rug"}),
            "<h2>Logs</h2><table><tr><th class=l>log</th><th class=l>status</th><th>samples</th>"
            "<th>β RMSE (deg)</th><th>rejected frames</th><th>valid samples</th></tr>",
            *rows, "</table>"]
    edges, counts = _histogram(np.asarray(vals, dtype=float), 30)
    return _page(title, meta, "\n".join(body), {"rmse_edges": edges, "rmse_counts": counts,
                                                  "rug": rug})


def _write(path: str, text: str) -> None:
    """Written as every output of the package is (_files.write_text_atomically): a failed
    write keeps the old page, a user's PATH.tmp is never touched."""
    write_text_atomically(path, text)


def write_drive_page(path: str, est: pd.DataFrame, inputs: Optional[pd.DataFrame] = None,
                     title: str = "sideslip drive report") -> None:
    _write(path, drive_page(est, inputs, title=title))


def write_fleet_page(path: str, records: List[Dict[str, Any]],
                     title: str = "sideslip fleet report") -> None:
    _write(path, fleet_page(records, title=title))


_DRIVE_FILES = ("t.txt", "vx.txt", "yawRate.txt", "ayCG.txt", "delta.txt", "beta_true.txt",
                "axCG.txt", "vy.txt", "truth.csv")


def _output_clash(a: argparse.Namespace) -> Optional[str]:
    """The input --output would overwrite (a drive's column file, the vehicle file, the log, the
    DBC, the summary), as the CLI refuses it (host/output_file.hpp), else None."""
    inputs = [getattr(a, k, None) for k in ("vehicle", "log", "dbc", "summary")]
    for folder in (getattr(a, "dataset", None), getattr(a, "truth", None)):
        if folder:
            inputs += [os.path.join(folder, f) for f in _DRIVE_FILES]
    for path in inputs:
        if path and os.path.exists(path) and os.path.exists(a.output) and \
                os.path.samefile(path, a.output):
            return path
    return None


class _BadSummary(Exception):
    """A fleet summary the report cannot be made from (exit 2, the message names it)."""


def _fleet_records(path: str) -> List[Dict[str, Any]]:
    """The fleet run's records, last per log, as fleet.load_done keeps them; but a missing or
    empty summary, or a line that is not a record (other than a torn last line, which a run
    cut off leaves), is an error naming the file and line, not a page of "0 logs"."""
    if not os.path.isfile(path):
        raise _BadSummary(f"{path}: no such file (the OUTPUT.jsonl of python3 -m sideslip.fleet)")
    with open(path, encoding="utf-8") as f:
        lines = f.read().split("\n")
    done: Dict[str, Dict[str, Any]] = {}
    last = max((i for i, ln in enumerate(lines) if ln.strip()), default=-1)
    for i, line in enumerate(lines):
        if not line.strip():
            continue
        try:
            r = json.loads(line)
        except json.JSONDecodeError:
            r = None
        if not isinstance(r, dict) or not isinstance(r.get("log"), str):
            if i == last and r is None:
                continue  # a torn last line
            raise _BadSummary(f"{path}:{i + 1}: not a fleet record (a JSON object with 'log')")
        done[r["log"]] = r
    if not done:
        raise _BadSummary(f"{path}: holds no fleet record")
    return list(done.values())


def main(argv: Optional[List[str]] = None) -> int:
    import sideslip

    p = argparse.ArgumentParser(prog="python3 -m sideslip.report",
                                description="Self-contained HTML report of a drive or a fleet")
    sub = p.add_subparsers(dest="kind", required=True)
    d = sub.add_parser("drive", help="one drive: beta vs reference, flags, inputs, errors")
    src = d.add_mutually_exclusive_group(required=True)
    src.add_argument("--dataset", help="text drive folder (Stanford layout)")
    src.add_argument("--log", help="candump log (run through the ECU application)")
    d.add_argument("--dbc", help="with --log: the bus DBC")
    d.add_argument("--truth", help="with --log: text drive the log came from (beta_true)")
    d.add_argument("--vehicle", required=True)
    d.add_argument("--estimator", default="fgls",
                   choices=["fgls", "kf", "batch", "nonlinear", "adaptive"])
    d.add_argument("--window", type=count)
    d.add_argument("--lag", type=count)
    d.add_argument("--title")
    d.add_argument("--output", required=True)
    f = sub.add_parser("fleet", help="a fleet run's summary (python3 -m sideslip.fleet)")
    f.add_argument("--summary", required=True, help="OUTPUT.jsonl of the fleet run")
    f.add_argument("--title", default="sideslip fleet report")
    f.add_argument("--output", required=True)
    a = p.parse_args(argv)
    if a.kind == "drive":
        # Options the run would not use are refused, as the CLI's estimate refuses them (the
        # page was the same with them).
        if a.dataset and (a.dbc or a.truth):
            p.error("--dbc / --truth: only with --log (a --dataset drive is its own reference)")
        if a.estimator in ("kf", "batch") and (a.window is not None or a.lag is not None):
            p.error(f"--window / --lag: {a.estimator} has no window and no lag")
    folder = os.path.dirname(os.path.abspath(a.output))
    if not os.path.isdir(folder):
        print(f"error: option --output: the folder {folder} does not exist: nothing written",
              file=sys.stderr)
        return 2
    clash = _output_clash(a)
    if clash:
        print(f"error: option --output: {a.output} is also the input {clash}: nothing written",
              file=sys.stderr)
        return 2
    try:
        if a.kind == "drive":
            v = sideslip.Vehicle.from_toml(a.vehicle)
            if a.dataset:
                inputs = sideslip.load_dataset(a.dataset)
                est = sideslip.estimate(v, inputs, estimator=a.estimator, window=a.window,
                                        lag=a.lag)
            else:
                if not a.dbc:
                    p.error("--log needs --dbc")
                est = sideslip.estimate_log(v, a.log, a.dbc, a.truth, estimator=a.estimator,
                                            window=a.window, lag=a.lag)
                inputs = sideslip.read_log(a.log, a.dbc)
            write_drive_page(a.output, est, inputs, a.title or (a.dataset or a.log))
        else:
            write_fleet_page(a.output, _fleet_records(a.summary), a.title)
    except (sideslip.InputError, _BadSummary) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    except OSError as e:  # an unreadable input, a full disk: named, exit 3 as the CLI's I/O
        print(f"error: {e}", file=sys.stderr)
        return 3
    print(f"report -> {a.output}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
