#!/usr/bin/python3
"""Browser test of `probgrasp report` (CTest label `browser`).

Builds a report from a small eval (one synth:bin scene, proposed + traditional, coarse
voxels) and its fused clouds (`eval --export-ply ... --report DIR`), opens it in headless
Chromium (Debian's `chromium`, SwiftShader WebGL) and checks:
  * no console errors / uncaught exceptions (stderr log and the page's #status);
  * the Table 4/5 cells equal `probgrasp table --format csv` of the same JSON, and the
    per-result cells (data-value) equal the JSON numbers exactly;
  * the sigma slider (#slider=F) shows exactly the points an independent count over the
    PLY files' sigma gives, fewer than without the slider;
  * the 3D canvas is not blank (screenshot pixel statistics), and hiding points with the
    slider changes what is drawn;
  * bad input (an unknown JSON kind) exits 1 with the field named and writes no folder;
  * the real nbv JSON and sim JSONL shapes (tests/data/report): no errors, the candidate
    table's cost_rad cells, one Fig 50 box per (policy, stage).
A missing chromium or a failed step FAILS the test (it never skips).
Usage: /usr/bin/python3 browser_test.py --cli build/bin/probgrasp --work DIR
"""
import argparse
import csv
import glob
import re
import io
import json
import os
import shutil
import subprocess
import sys
from html.parser import HTMLParser

import matplotlib.image as mpimg
import numpy as np

FAILURES = []


def check(cond, what):
    print(("ok   " if cond else "FAIL ") + what)
    if not cond:
        FAILURES.append(what)


def run(cmd, **kw):
    print("+ " + " ".join(cmd), flush=True)
    return subprocess.run(cmd, capture_output=True, text=True, **kw)


class Dom(HTMLParser):
    """Collects tables by id (cells' text and data-value) and the text of elements by id."""

    def __init__(self):
        super().__init__()
        self.tables, self.text, self.attrs = {}, {}, {}
        self._table, self._row, self._cell, self._ids = None, None, None, []

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if "id" in a:
            self.attrs[a["id"]] = a
            self.text.setdefault(a["id"], "")
        self._ids.append(a.get("id"))
        if tag == "table" and a.get("id"):
            self._table = self.tables.setdefault(a["id"], [])
        elif tag == "tr" and self._table is not None:
            self._row = []
            self._table.append(self._row)
        elif tag in ("td", "th") and self._row is not None:
            self._cell = {"text": "", "value": a.get("data-value"), "th": tag == "th"}
            self._row.append(self._cell)

    def handle_endtag(self, tag):
        if self._ids:
            self._ids.pop()
        if tag == "table":
            self._table = None
        elif tag in ("td", "th"):
            self._cell = None

    def handle_data(self, data):
        if self._cell is not None:
            self._cell["text"] += data
        for i in self._ids:
            if i:
                self.text[i] += data


def chromium(args, url, work, log_name):
    exe = shutil.which("chromium")
    if not exe:
        check(False, "chromium is installed (tools/install-deps.sh installs Debian's chromium)")
        return None
    cmd = [exe, "--headless", "--no-sandbox", "--disable-gpu", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
           "--hide-scrollbars", "--window-size=1600,1400", "--virtual-time-budget=20000", "--enable-logging=stderr", "--v=0",
           "--user-data-dir=" + os.path.join(work, "chrome-profile")] + args + [url]
    r = run(cmd, timeout=240)
    with open(os.path.join(work, log_name), "w") as f:
        f.write(r.stderr)
    bad = [l for l in r.stderr.splitlines() if "Uncaught" in l or ":ERROR:CONSOLE" in l
           or ("CONSOLE" in l and "Error" in l and "GL Driver" not in l)]
    check(r.returncode == 0, f"chromium {' '.join(args)} exits 0 ({r.returncode})")
    check(not bad, f"no console errors in {log_name}: {bad[:3]}")
    return r.stdout


def dom_of(url, work, name):
    out = chromium(["--dump-dom"], url, work, name + ".log")
    if out is None:
        return None
    with open(os.path.join(work, name + ".html"), "w") as f:
        f.write(out)
    d = Dom()
    d.feed(out)
    return d


def read_sigma(path):
    """sigma of a binary little-endian float PLY (the eval exports), read independently."""
    with open(path, "rb") as f:
        props, n = [], 0
        while True:
            line = f.readline().decode().strip()
            if line.startswith("element vertex"):
                n = int(line.split()[2])
            elif line.startswith("property"):
                props.append(line.split()[1:])
            elif line == "end_header":
                break
        types = {"float": "<f4", "uchar": "u1", "double": "<f8"}
        dt = np.dtype([(p[1], types[p[0]]) for p in props])
        return np.frombuffer(f.read(n * dt.itemsize), dtype=dt, count=n)["sigma"].astype(np.float64)


def p99(s):
    s = np.sort(s[np.isfinite(s)])
    return s[min(len(s) - 1, int(0.99 * (len(s) - 1) + 0.5))]


def non_background(png, rect):
    img = mpimg.imread(png)[..., :3]
    x, y, w, h = rect
    crop = (img[y + 2:y + h - 2, x + 2:x + w - 2] * 255).round().astype(int)
    diff = np.abs(crop - np.array([244, 244, 244])).max(axis=2) > 30
    colours = len({tuple(c) for c in crop.reshape(-1, 3)[::7]})
    return diff.mean(), colours


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--cli", required=True)
    ap.add_argument("--work", required=True)
    a = ap.parse_args()
    work = os.path.abspath(a.work)
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    rj, ply, rep = os.path.join(work, "r.json"), os.path.join(work, "ply"), os.path.join(work, "rep")
    r = run([a.cli, "eval", "synth:bin?fill=low&material=matte", "--variants", "proposed,traditional",
             "--voxel-size", "0.002", "--truncation", "0.006", "--out", rj, "--export-ply", ply, "--report", rep])
    check(r.returncode == 0, "eval --report exits 0: " + r.stderr[-500:])
    if r.returncode:
        return
    url = "file://" + os.path.join(rep, "index.html")
    doc = json.load(open(rj))

    # 1. The page loads without errors.
    d = dom_of(url, work, "dom")
    if d is None:
        return
    st = d.attrs.get("status", {})
    check(st.get("data-errors") == "0" and st.get("class") == "ok", f"#status ok: {d.text.get('status')!r}")

    # 2. Tables 4/5 equal `probgrasp table --format csv`; the per-result cells equal the JSON.
    for kind, tid in (("reconstruction", "s0-table4"), ("uncertainty", "s0-table5")):
        t = run([a.cli, "table", rj, "--kind", kind, "--format", "csv"])
        want = [row for row in csv.reader(io.StringIO(t.stdout)) if row]
        got = [[c["text"] for c in row] for row in d.tables.get(tid, [])]
        check(t.returncode == 0 and got == want, f"{tid} equals `probgrasp table --kind {kind} --format csv`: {got} vs {want}")
    rows = d.tables.get("s0-results", [])
    header = [c["text"] for c in rows[0]] if rows else []
    body = rows[1:]
    check(len(body) == len(doc["results"]) == 2, f"one row per scene x variant ({len(body)})")
    mismatches = 0
    for res, row in zip(doc["results"], body):
        for k, cell in zip(header, row):
            v = res.get(k)
            if isinstance(v, (int, float)) and not isinstance(v, bool):
                mismatches += float(cell["value"]) != float(v)
            else:
                mismatches += cell["value"] != ("" if v is None else str(v))
    check(rows and mismatches == 0, f"per-result cells equal the JSON values ({mismatches} mismatches)")

    # 3. The sigma slider: an independent count over the PLYs' sigma. Visible by default:
    # the first reconstruction cloud and the first ground truth (sorted file names).
    sig = sorted(glob.glob(os.path.join(ply, "*_sigma_unthresholded.ply")))
    gts = sorted(glob.glob(os.path.join(ply, "*_gt.ply")))
    every = [read_sigma(p) for p in sig + gts]
    lo = min(s[np.isfinite(s)].min() for s in every)
    hi = max(p99(s) for s in every)
    shown = [read_sigma(sig[0]), read_sigma(gts[0])]
    full = int(d.text.get("visible-count", "-1"))
    check(full == sum(len(s) for s in shown), f"without the slider every shown point is visible ({full})")
    counts = {}
    for f in (0.5, 0.2):
        ds = dom_of(url + f"#slider={f}", work, f"dom_slider_{f}")
        thr = lo + (hi - lo) * round(1000 * f) / 1000
        want = int(sum(np.count_nonzero(~(s > thr)) for s in shown))
        got = int(ds.text.get("visible-count", "-1")) if ds else -1
        counts[f] = got
        check(got == want, f"#slider={f}: visible {got} == independent count {want} (sigma_thr {thr:.6g})")
    check(0 < counts[0.2] < counts[0.5] < full, f"the slider hides points: {counts[0.2]} < {counts[0.5]} < {full}")

    # 4. The canvas is not blank, and the slider changes what is drawn.
    rect = [int(v) for v in d.text.get("viewer-rect", "0,0,0,0").split(",")]
    stats = {}
    for name, h in (("full", ""), ("slider0", "#slider=0")):
        png = os.path.join(work, f"shot_{name}.png")
        chromium(["--screenshot=" + png], url + h, work, f"shot_{name}.log")
        stats[name] = non_background(png, rect) if os.path.exists(png) and rect[2] > 0 else (0, 0)
    frac, colours = stats["full"]
    check(frac > 0.01 and colours > 20, f"3D canvas not blank: {100 * frac:.1f} % drawn pixels, {colours} colours")
    check(stats["slider0"][0] < 0.5 * frac, f"slider 0 draws less: {100 * stats['slider0'][0]:.2f} % vs {100 * frac:.1f} %")

    # 5. Bad input: exit 1, the field named, no folder written.
    bad = os.path.join(work, "bad.json")
    with open(bad, "w") as f:
        json.dump({"command": "frobnicate"}, f)
    r = run([a.cli, "report", bad, "--out", os.path.join(work, "bad_rep")])
    check(r.returncode == 1 and "command" in r.stderr and not os.path.exists(os.path.join(work, "bad_rep")),
          f"unknown JSON kind: exit {r.returncode}, {r.stderr.strip()[:200]}")

    # 6. The real shapes of `probgrasp nbv` and `probgrasp sim` (tests/data/report, trimmed
    # real outputs): no errors, every candidate in the table, one Fig 50 box per
    # (policy, stage) of the trials' wall.stage_total_ms.
    data = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "data", "report")
    nbv, sim = os.path.join(data, "nbv_real.json"), os.path.join(data, "sim_trials_real.jsonl")
    rep2 = os.path.join(work, "rep_real")
    r = run([a.cli, "report", nbv, sim, "--out", rep2])
    check(r.returncode == 0, "report of the real nbv + sim outputs exits 0: " + r.stderr[-300:])
    if r.returncode:
        return
    d2 = dom_of("file://" + os.path.join(rep2, "index.html"), work, "dom_real")
    if d2 is None:
        return
    st = d2.attrs.get("status", {})
    check(st.get("data-errors") == "0" and st.get("class") == "ok", f"real outputs: #status ok: {d2.text.get('status')!r}")
    cands = json.load(open(nbv))["candidates"]
    t = d2.tables.get("s0-candidates", [])
    check(len(t) == len(cands) + 1, f"nbv table: {len(t) - 1} rows for {len(cands)} candidates")
    if t:
        head = [c["text"].strip() for c in t[0]]
        check("cost_rad" in head and all(float(row[head.index("cost_rad")]["value"]) == c["cost_rad"] for row, c in zip(t[1:], cands)),
              "nbv table: cost_rad cells equal the JSON")
    trials = [json.loads(l) for l in open(sim) if l.strip()]
    want = {(t["policy"], k) for t in trials for k in t["wall"]["stage_total_ms"]}
    dump = open(os.path.join(work, "dom_real.html")).read()
    got = {tuple(x.split(" ", 1)[::-1]) for x in re.findall(r'class="box" data-label="([^"]+)"', dump)}
    check("s1-fig50" in dump and got == want, f"Fig 50: boxes {sorted(got)} == (policy, stage) of the trials {sorted(want)}")


if __name__ == "__main__":
    main()
    if FAILURES:
        print(f"{len(FAILURES)} check(s) failed")
        sys.exit(1)
    print("all browser checks passed")
