#!/usr/bin/env python3
"""Labels against the simulator's truth, by landmark and source (issue 4).

For every row of labels.csv whose landmark is visible in truth.csv: IoU with the truth box
(on the panorama's cylinder). Prints, per (landmark, source), the rows, the share with IoU >=
0.5 and the mean IoU. With ANCHORS and LANDMARK, also lists that landmark's rows below 0.5
with the anchor box and the truth tag box.

  bench/labels_vs_truth.py RECORDING LABELS [ANCHORS LANDMARK]
"""
import csv, sys, collections, json, os

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from landmarks_accuracy import iou as panorama_iou  # noqa: E402
rec, labels = sys.argv[1], sys.argv[2]
W = json.load(open(rec + "/recording.json"))["camera"]["width"]
truth = {}
for r in csv.DictReader(open(rec + "/truth.csv")):
    if r["visible"] == "1": truth[(int(r["frame"]), r["kind"], int(r["id"]))] = [float(r[k]) for k in "xywh"]
def iou(a, b):
    return panorama_iou(a, b, W)
st = collections.defaultdict(list)
for r in csv.DictReader(open(labels)):
    t = truth.get((int(r["frame"]), "landmark", int(r["landmark"])))
    if t is None: continue
    st[(int(r["landmark"]), r["source"])].append(iou([float(r[k]) for k in "xywh"], t))
for k in sorted(st):
    v = st[k]; print(k, len(v), "agree %.1f%%" % (100 * sum(x >= 0.5 for x in v) / len(v)), "mean IoU %.3f" % (sum(v) / len(v)))
if len(sys.argv) < 5:
    sys.exit(0)
anch = {}
for r in csv.DictReader(open(sys.argv[3])):
    anch[(int(r["frame"]), int(r["id"]))] = [round(float(r[k])) for k in "xywh"]
for r in csv.DictReader(open(labels)):
    l = int(r["landmark"])
    if l != int(sys.argv[4]): continue
    t = truth.get((int(r["frame"]), "landmark", l)); tag = truth.get((int(r["frame"]), "tag", l))
    if t is None: continue
    b = [float(r[k]) for k in "xywh"]
    i = iou(b, t)
    if i < 0.5: print(r["frame"], r["source"], "IoU %.2f" % i, "label", [round(x) for x in b], "truth", [round(x) for x in t], "anchor", anch.get((int(r["frame"]), l)), "truth tag", [round(x) for x in tag] if tag else None)
