#!/usr/bin/env python3
"""Fusion variants on a localize estimates.csv (issue 5 analysis; not the shipped fusion).

Re-fuses the per-landmark rows (estimator landmark/<id>, weight = 1 / validation error) of an
estimates.csv against the test recording's truth: the plain weighted average (what
`slowmark localize` writes), without landmark 0, and with a consensus gate that drops an
estimate farther than G m from the weighted mean of the others (unless it has the largest
weight). Prints the median Euclidean error of each.

  bench/fusion_variants.py ESTIMATES.csv TEST_RECORDING
"""
import csv, math, collections, statistics, sys
est, rec = sys.argv[1], sys.argv[2]
truth = {int(r["frame"]): (float(r["x"]), float(r["y"])) for r in csv.DictReader(open(rec + "/frames.csv"))}
per = collections.defaultdict(dict)
for r in csv.DictReader(open(est)):
    if r["estimator"].startswith("landmark/"):
        per[int(r["frame"])][r["estimator"]] = (float(r["x"]), float(r["y"]), float(r["weight"]))
def med(errs): return statistics.median(errs) if errs else float("nan")
def fuse(ests, drop=(), gate=None):
    e = {k: v for k, v in ests.items() if k not in drop}
    if gate is not None and len(e) >= 2:
        # drop estimates farther than `gate` m from the weighted mean of the others
        keep = {}
        for k, v in e.items():
            o = [w for kk, w in e.items() if kk != k]
            W = sum(w[2] for w in o); mx = sum(w[0] * w[2] for w in o) / W; my = sum(w[1] * w[2] for w in o) / W
            if math.hypot(v[0] - mx, v[1] - my) <= gate or v[2] >= max(w[2] for w in o): keep[k] = v
        e = keep
    if not e: return None
    W = sum(v[2] for v in e.values())
    return (sum(v[0] * v[2] for v in e.values()) / W, sum(v[1] * v[2] for v in e.values()) / W)
for name, kw in (("all", {}), ("without landmark/0", {"drop": ("landmark/0",)}), ("gate 3 m", {"gate": 3.0}), ("gate 2 m", {"gate": 2.0})):
    errs = []
    for f, e in per.items():
        p = fuse(e, **kw)
        if p: errs.append(math.hypot(p[0] - truth[f][0], p[1] - truth[f][1]))
    print("%-20s median %.2f m over %d frames" % (name, med(errs), len(errs)))
