#!/usr/bin/env python3
"""Which drawn frames give the best box-unit landmark spec (issue 4, docs/results/landmarks.md).

For each landmark, defines the spec from truth boxes drawn in 1 or 5 frames (the largest or
the median-sized tag detection in each of 5 consecutive slices of the run; the landmark in
full view) in anchor-box units, applies it to every anchor row and prints the share of rows
whose box has IoU >= 0.5 with the truth and the mean IoU.

  bench/define_frames_choice.py RECORDING ANCHORS [IMAGE_HEIGHT=240 IMAGE_WIDTH=1440]
"""
import csv, math, collections, sys, statistics
rec, anchors_csv = sys.argv[1], sys.argv[2]
H = int(sys.argv[3]) if len(sys.argv) > 3 else 240
truth = {}
for r in csv.DictReader(open(rec + "/truth.csv")):
    if r["visible"] == "1": truth[(int(r["frame"]), r["kind"], int(r["id"]))] = [float(r[k]) for k in "xywh"]
anch = collections.defaultdict(dict); allrows = collections.defaultdict(dict)
for r in csv.DictReader(open(anchors_csv)):
    allrows[int(r["id"])][int(r["frame"])] = [float(r[k]) for k in "xywh"]
    if r["source"] == "detector": anch[int(r["id"])][int(r["frame"])] = [float(r[k]) for k in "xywh"]
W = int(sys.argv[4]) if len(sys.argv) > 4 else 1440
def spec(a, b):
    dx = (b[0] + b[2] / 2) - (a[0] + a[2] / 2)
    if dx > W / 2: dx -= W
    if dx < -W / 2: dx += W
    return (dx / a[2], ((b[1] + b[3] / 2) - (a[1] + a[3] / 2)) / a[3], math.log(b[2] / a[2]), math.log(b[3] / a[3]))
def apply(s, a):
    w, h = math.exp(s[2]) * a[2], math.exp(s[3]) * a[3]
    return [a[0] + a[2] / 2 + s[0] * a[2] - w / 2, a[1] + a[3] / 2 + s[1] * a[3] - h / 2, w, h]
def iou(a, b):
    dx = b[0] - a[0]
    if dx > W / 2: b = [b[0] - W] + b[1:]
    if dx < -W / 2: b = [b[0] + W] + b[1:]
    ix = max(0, min(a[0] + a[2], b[0] + b[2]) - max(a[0], b[0])); iy = max(0, min(a[1] + a[3], b[1] + b[3]) - max(a[1], b[1]))
    return ix * iy / (a[2] * a[3] + b[2] * b[3] - ix * iy)
def evaluate(l, s):
    ious = []
    for f, a in allrows[l].items():
        t = truth.get((f, "landmark", l))
        if t is None: continue
        ious.append(iou(apply(s, a), t))
    n = len(ious)
    return "agree %.1f%% meanIoU %.3f" % (100 * sum(i >= .5 for i in ious) / n, sum(ious) / n)
for l in (0, 1, 2):
    det = {f: a for f, a in anch[l].items() if (f, "landmark", l) in truth and truth[(f, "landmark", l)][1] >= 1 and sum(truth[(f, "landmark", l)][1::2]) <= H - 1}
    fs = sorted(det)
    for rule in ("largest", "median"):
        for k in (1, 5):
            picks = []
            for i in range(k):
                sl = fs[i * len(fs) // k:(i + 1) * len(fs) // k]
                if not sl: continue
                if rule == "largest": picks.append(max(sl, key=lambda f: det[f][2] * det[f][3]))
                else: picks.append(sorted(sl, key=lambda f: det[f][2] * det[f][3])[len(sl) // 2])
            specs = [spec(det[f], truth[(f, "landmark", l)]) for f in picks]
            s = tuple(statistics.median(x[j] for x in specs) for j in range(4))
            print(l, rule, k, evaluate(l, s))
