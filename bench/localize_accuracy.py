#!/usr/bin/env python3
"""Localization accuracy benchmarks (issue 5, item 8; issue 6, section 6).

Three settings, each run end to end through the `slowmark` command line:

  table1    ICIAP Table 1 on sim18: a random mapping traversal with anchors, a test grid
            (every 0.5 m, ~1190 positions) without anchors, same condition, 3 landmarks.
  temporal  ICIAP Table 2 (temporal generalization) on small and big: mapping on the border
            run under sunny with anchors; tests on the border run under overcast and evening
            with --dynamic (people, moved furniture), without anchors. Landmarks alone are
            compared with landmarks plus the binary-code prior (issue 6).
  scaling   ICIAP §4.3 / Fig. 4 on small: ten random landmarks around one anchor (the anchor
            with the most detector rows; `landmarks define --random 10`), a random mapping
            traversal with anchors, a test grid without; the median error against the number of
            landmarks over 50 random orders (`evaluate --scaling`), plotted by `report --scaling`.

Every stage is timed (wall and CPU time, peak resident memory of the child process). The
pipeline is: simulate -> anchors -> define (boxes drawn in --define-boxes frames per landmark,
default 5: the truth box where the landmark's tag is detected largest in each of 5 consecutive
slices of the mapping run, as `slowmark demo` does; 1 = the paper's single box) ->
label -> train the detector -> map (landmark-SFA with the binary prior; Fourier-SFA) ->
localize -> evaluate -> report. Results go to docs/results/localize_<setting>.md and .json.

Example:
  python3 bench/localize_accuracy.py --setting table1 --map-frames 6000 --work /tmp/loc_t1
"""
import argparse
import csv
import datetime
import json
import math
import os
import shutil
import statistics
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import landmarks_accuracy as la  # noqa: E402  (read_truth, read_rows, cpu_model)

from bench_common import replacing

LOG = []


def run(cmd, output=None, reuse=False):
    """Runs cmd; returns {wall_s, cpu_s, peak_mib}, or None when reused."""
    cmd = replacing(cmd)
    if reuse and output and os.path.exists(output):
        return None
    LOG.append(" ".join(cmd))
    print("+", " ".join(cmd), flush=True)
    t0 = time.time()
    p = subprocess.Popen(cmd)
    _, status, ru = os.wait4(p.pid, 0)
    wall = time.time() - t0
    code = os.waitstatus_to_exitcode(status)
    if code != 0:
        sys.exit("command failed (exit %d): %s" % (code, " ".join(cmd)))
    return {"wall_s": wall, "cpu_s": ru.ru_utime + ru.ru_stime, "peak_mib": ru.ru_maxrss / 1024.0}


def simulate(a, scene, out, opts):
    if not os.path.exists(os.path.join(out, "frames.csv")):
        run([a.slowmark, "-q", "simulate", "--scene", scene, "--samples", str(a.samples), "--out", out, "--force"]
            + opts)


def define_landmarks(a, mapping, anchors_csv, out):
    """Mode (a) per landmark: the truth boxes in --define-boxes frames (la.drawing_frames)."""
    truth = la.read_truth(mapping)
    anchors = la.read_rows(anchors_csv, "id")
    if os.path.exists(out):
        os.remove(out)
    ids = sorted({k[1] for k in truth if k[0] == "landmark"})
    defined = {}
    for i in ids:
        cmd, d = la.define_command(a.slowmark, mapping, anchors_csv, anchors, truth, i, a.define_boxes, out)
        if cmd is None:
            print("landmark %d: its tag is never detected together with a visible landmark; skipped" % i)
            continue
        defined[i] = d
        run(cmd)
    return defined


def positions(recording):
    xs, ys = [], []
    with open(os.path.join(recording, "frames.csv")) as f:
        head = f.readline().strip().split(",")
        ix, iy = head.index("x"), head.index("y")
        for line in f:
            v = line.strip().split(",")
            xs.append(float(v[ix]))
            ys.append(float(v[iy]))
    return xs, ys


def centre_baseline(mapping, test):
    """Median error on `test` of always answering the centre of the mapped area (the bounding
    box of the mapping recording's truth), and the number of test frames."""
    mx, my = positions(mapping)
    cx, cy = (min(mx) + max(mx)) / 2, (min(my) + max(my)) / 2
    xs, ys = positions(test)
    return statistics.median(math.hypot(x - cx, y - cy) for x, y in zip(xs, ys)), len(xs)


def visible_detection(test, estimates_csv):
    """Per landmark id: the frames truth.csv marks it visible in, and of them the share with a
    landmark estimate (a detection): Table 1's detection rate as a share of the frames in which
    the landmark is visible (the owner's ruling 2 in issue 28; `detection_rate` of evaluate is
    the share of all test frames, as the paper counts)."""
    visible = {}
    with open(os.path.join(test, "truth.csv")) as f:
        for r in csv.DictReader(f):
            if r["kind"] == "landmark" and r["visible"] == "1":
                visible.setdefault(int(r["id"]), set()).add(int(r["frame"]))
    detected = {}
    with open(estimates_csv) as f:
        for r in csv.DictReader(f):
            if r["estimator"].startswith("landmark/"):
                detected.setdefault(int(r["estimator"].split("/")[1]), set()).add(int(r["frame"]))
    return {str(i): {"visible_frames": len(v), "detected": len(v & detected.get(i, set())),
                     "rate": len(v & detected.get(i, set())) / len(v) if v else 0.0}
            for i, v in sorted(visible.items())}


def evaluate(a, test, estimates, out):
    run([a.slowmark, "-q", "evaluate", "--recording", test, "--estimates"] + estimates + ["--out", out])
    return json.load(open(out))


def learn_landmarks(a, scene, mapping, work, define):
    """anchors -> define(r, anchors_csv, landmarks_json) -> label -> train the detector.
    Returns the result dict (stage times), landmarks.json and the detector folder."""
    th = ["--threads", str(a.threads)]
    r = {"scene": scene, "stages": {}, "tests": {}}
    anchors = os.path.join(work, "anchors.csv")
    r["stages"]["anchors"] = run([a.slowmark, "-q", "anchors", "--recording", mapping, "--out", anchors] + th, anchors,
                                 a.reuse)
    lm = os.path.join(work, "landmarks.json")
    define(r, anchors, lm)
    labels = os.path.join(work, "labels.csv")
    r["stages"]["label"] = run([a.slowmark, "-q", "landmarks", "label", "--recording", mapping, "--anchors", anchors,
                                "--landmarks", lm, "--out", labels], labels, a.reuse)
    det = os.path.join(work, "detector")
    r["stages"]["train_detector"] = run([a.slowmark, "-q", "landmarks", "train", "--recording", mapping, "--labels",
                                         labels, "--landmarks", lm, "--out", det, "--force"] + th,
                                        os.path.join(det, "model.json"), a.reuse)
    return r, lm, det


def pipeline(a, scene, mapping, tests, work):
    """Runs everything after simulation for one mapping recording and its test recordings."""
    def define(r, anchors, lm):
        if not (a.reuse and os.path.exists(lm)):
            r["defined"] = define_landmarks(a, mapping, anchors, lm)

    r, lm, det = learn_landmarks(a, scene, mapping, work, define)
    model = os.path.join(work, "model")
    r["stages"]["map_landmark_sfa"] = run([a.slowmark, "-q", "map", "--recording", mapping, "--landmarks", lm,
                                           "--detector", det, "--prior", "binary", "--out", model, "--force"],
                                          os.path.join(model, "model.json"), a.reuse)
    fmodel = os.path.join(work, "model_fourier")
    r["stages"]["map_fourier_sfa"] = run([a.slowmark, "-q", "map", "--method", "fourier-sfa", "--recording", mapping,
                                          "--out", fmodel, "--force"], os.path.join(fmodel, "model.json"), a.reuse)
    r["model"] = json.load(open(os.path.join(model, "model.json")))["estimators"]
    for name, test in tests.items():
        t = {"frames": None}
        out = lambda s: os.path.join(work, "%s_%s" % (name, s))  # noqa: E731
        t["localize"] = run([a.slowmark, "-q", "localize", "--recording", test, "--model", model, "--out",
                             out("landmarks.csv")], out("landmarks.csv"), a.reuse)
        t["localize_prior"] = run([a.slowmark, "-q", "localize", "--recording", test, "--model", model, "--prior",
                                   "binary", "--gate", str(a.gate), "--out", out("prior.csv")], out("prior.csv"),
                                  a.reuse)
        t["localize_fourier"] = run([a.slowmark, "-q", "localize", "--recording", test, "--model", fmodel, "--out",
                                     out("fourier.csv")], out("fourier.csv"), a.reuse)
        t["metrics"] = evaluate(a, test, [out("landmarks.csv"), out("fourier.csv")], out("metrics.json"))
        t["metrics_prior"] = evaluate(a, test, [out("prior.csv")], out("metrics_prior.json"))
        t["centre_median_m"], t["frames"] = centre_baseline(mapping, test)
        t["visible_detection"] = visible_detection(test, out("landmarks.csv"))
        run([a.slowmark, "-q", "report", "--recording", test, "--estimates", out("landmarks.csv"), out("fourier.csv"),
             "--out", out("report")])
        r["tests"][name] = t
    return r


def table1(a):
    w = a.work
    os.makedirs(w, exist_ok=True)
    mapping = os.path.join(w, "map_random_sunny")
    test = os.path.join(w, "test_grid_sunny")
    simulate(a, "sim18", mapping, ["--trajectory", "random", "--frames", str(a.map_frames), "--anchors", "on",
                                   "--condition", "sunny", "--seed", "21"])
    simulate(a, "sim18", test, ["--trajectory", "grid", "--anchors", "off", "--condition", "sunny", "--seed", "12"])
    return {"sim18": pipeline(a, "sim18", mapping, {"grid_sunny": test}, w)}


def temporal(a):
    results = {}
    for scene in a.scenes.split(","):
        w = os.path.join(a.work, scene)
        os.makedirs(w, exist_ok=True)
        mapping = os.path.join(w, "map_border_sunny")
        frames = a.map_frames if a.map_frames else 0
        simulate(a, scene, mapping, ["--trajectory", "border", "--frames", str(frames), "--anchors", "on",
                                     "--condition", "sunny", "--seed", "31"])
        tests = {}
        for i, cond in enumerate(("overcast", "evening")):
            tests[cond] = os.path.join(w, "test_border_%s_dynamic" % cond)
            simulate(a, scene, tests[cond], ["--trajectory", "border", "--frames", str(a.test_frames), "--anchors",
                                             "off", "--condition", cond, "--dynamic", "--seed", str(32 + i)])
        results[scene] = pipeline(a, scene, mapping, tests, w)
    return results


def busiest_anchor(anchors_csv):
    counts = {}
    for (aid, _), (_, row) in la.read_rows(anchors_csv, "id").items():
        if row["source"] == "detector":
            counts[aid] = counts.get(aid, 0) + 1
    return max(sorted(counts), key=lambda k: counts[k])


def scaling(a):
    w = os.path.join(a.work, "small")
    os.makedirs(w, exist_ok=True)
    mapping = os.path.join(w, "map_random_sunny")
    test = os.path.join(w, "test_grid_sunny")
    simulate(a, "small", mapping, ["--trajectory", "random", "--frames", str(a.map_frames), "--anchors", "on",
                                   "--condition", "sunny", "--seed", "41"])
    simulate(a, "small", test, ["--trajectory", "grid", "--anchors", "off", "--condition", "sunny", "--seed", "42"])
    def define(r, anchors, lm):
        r["anchor"] = busiest_anchor(anchors)
        run([a.slowmark, "-q", "landmarks", "define", "--recording", mapping, "--anchors", anchors, "--anchor",
             str(r["anchor"]), "--random", str(a.landmarks), "--seed", "7", "--out", lm], lm, a.reuse)

    r, lm, det = learn_landmarks(a, "small", mapping, w, define)
    model = os.path.join(w, "model")
    r["stages"]["map_landmark_sfa"] = run([a.slowmark, "-q", "map", "--recording", mapping, "--landmarks", lm,
                                           "--detector", det, "--drop-undetected", "--out", model, "--force"],
                                          os.path.join(model, "model.json"), a.reuse)
    manifest = json.load(open(os.path.join(model, "model.json")))
    r["model"] = manifest["estimators"]
    r["dropped"] = manifest["options"].get("dropped_landmarks", [])
    est = os.path.join(w, "grid_landmarks.csv")
    t = {"localize": run([a.slowmark, "-q", "localize", "--recording", test, "--model", model, "--out", est], est,
                         a.reuse)}
    sc = os.path.join(w, "scaling.json")
    run([a.slowmark, "-q", "evaluate", "--recording", test, "--estimates", est, "--scaling", sc, "--permutations",
         str(a.permutations), "--out", os.path.join(w, "grid_metrics.json")])
    t["metrics"] = json.load(open(os.path.join(w, "grid_metrics.json")))
    t["scaling"] = json.load(open(sc))
    t["centre_median_m"], t["frames"] = centre_baseline(mapping, test)
    rep = os.path.join(w, "report")
    run([a.slowmark, "-q", "report", "--recording", test, "--estimates", est, "--scaling", sc, "--out", rep])
    os.makedirs(a.images, exist_ok=True)
    shutil.copy(os.path.join(rep, "scaling.png"), os.path.join(a.images, "scaling_small.png"))
    r["tests"]["grid_sunny"] = t
    return {"small": r}


def scaling_table(results):
    r = results["small"]
    t = r["tests"]["grid_sunny"]
    L = ["### small: %d random landmarks around anchor %d, test grid (%d frames)\n" % (
        len(t["scaling"]["landmarks"]), r["anchor"], t["frames"])]
    L.append("| landmarks | median error (median over %d orders) | 25-75 %% over orders | frames with an estimate |"
             % t["scaling"]["permutations"])
    L.append("|---|---|---|---|")
    for p in t["scaling"]["points"]:
        L.append("| %d | %.2f m | %.2f-%.2f m | %.0f %% |" % (p["landmarks"], p["median_m"], p["p25_m"], p["p75_m"],
                                                           100 * p["coverage"]))
    if r["dropped"]:
        L.append("\nDropped by `map --drop-undetected` (detected in fewer than 50 mapping frames): " +
                 ", ".join("landmark %d (%d views)" % (d["landmark"], d["views"]) for d in r["dropped"]) + ".")
    L.append("\nAlways answering the centre of the mapped area: %.2f m.\n" % t["centre_median_m"])
    L.append("![scaling](../images/scaling_small.png)\n")
    L.append("| estimator | validation median | weight | training views | test median [detection rate] |")
    L.append("|---|---|---|---|---|")
    est = {e["estimator"]: e for e in t["metrics"]["estimators"]}
    for e in r["model"]:
        m = est.get("landmark/%d" % e["landmark_id"])
        L.append("| %s | %.2f m | %.3f | %d | %s |" % (e["name"], e["validation_median_m"], e["weight"],
                                                    e["train_samples"] + e["validation_samples"],
                                                    fmt_m(m) if m else "never detected"))
    L.append("")
    L.append("| stage | wall | CPU | peak memory |")
    L.append("|---|---|---|---|")
    for stage, s in list(r["stages"].items()) + [("localize (%d frames)" % t["frames"], t["localize"])]:
        if s:
            L.append("| %s | %.0f s | %.0f s | %.0f MiB |" % (stage, s["wall_s"], s["cpu_s"], s["peak_mib"]))
    L.append("")
    return L


def fmt_m(e):
    return "%.2f m [%.0f %%]" % (e["median_m"], 100 * e["detection_rate"])


def table(results):
    L = []
    for scene, r in results.items():
        ids = sorted(e["landmark_id"] for e in r["model"] if e["landmark_id"] >= 0)
        L.append("### %s\n" % scene)
        L.append("| test | " + " | ".join("landmark %d" % i for i in ids) +
                 " | combined | combined + prior | prior alone | Fourier-SFA | always the mapped centre |")
        L.append("|---|" + "---|" * (len(ids) + 5))
        for name, t in r["tests"].items():
            est = {e["estimator"]: e for e in t["metrics"]["estimators"]}
            estp = {e["estimator"]: e for e in t["metrics_prior"]["estimators"]}
            cells = [fmt_m(est["landmark/%d" % i]) if "landmark/%d" % i in est else "-" for i in ids]
            cells.append(fmt_m(est["fused"]) if "fused" in est else "-")
            cells.append(fmt_m(estp["fused"]) if "fused" in estp else "-")
            cells.append(fmt_m(estp["prior"]) if "prior" in estp else "-")
            cells.append(fmt_m(est["fourier-sfa"]) if "fourier-sfa" in est else "-")
            cells.append("%.2f m" % t["centre_median_m"])
            L.append("| %s | %s |" % (name, " | ".join(cells)))
        L.append("\nEach cell: median Euclidean error [share of test frames with an estimate]. Mean and p90 per "
                 "estimator are in the .json.\n")
        L.append("Detection rate per landmark, as a share of all test frames (the paper's) and of the frames in "
                 "which truth.csv marks the landmark visible (the target's):\n")
        L.append("| test | " + " | ".join("landmark %d" % i for i in ids) + " |")
        L.append("|---|" + "---|" * len(ids))
        for name, t in r["tests"].items():
            est = {e["estimator"]: e for e in t["metrics"]["estimators"]}
            vis = t.get("visible_detection", {})
            cells = []
            for i in ids:
                e, v = est.get("landmark/%d" % i), vis.get(str(i))
                cells.append("%s of all; %s" % ("%.1f %%" % (100 * e["detection_rate"]) if e else "-",
                                                "%.1f %% of %d visible" % (100 * v["rate"], v["visible_frames"])
                                                if v else "-"))
            L.append("| %s | %s |" % (name, " | ".join(cells)))
        L.append("")
        L.append("| stage | wall | CPU | peak memory |")
        L.append("|---|---|---|---|")
        for stage, s in r["stages"].items():
            if s:
                L.append("| %s | %.0f s | %.0f s | %.0f MiB |" % (stage, s["wall_s"], s["cpu_s"], s["peak_mib"]))
        for name, t in r["tests"].items():
            s = t["localize"]
            if s:
                L.append("| localize %s (%d frames, landmarks) | %.0f s (%.1f frames/s) | %.0f s | %.0f MiB |" % (
                    name, t["frames"], s["wall_s"], t["frames"] / s["wall_s"], s["cpu_s"], s["peak_mib"]))
        L.append("")
        L.append("| estimator | validation median | weight | training views |")
        L.append("|---|---|---|---|")
        for e in r["model"]:
            L.append("| %s | %.2f m | %.3f | %d |" % (e["name"], e["validation_median_m"], e["weight"],
                                                     e["train_samples"] + e["validation_samples"]))
        L.append("")
    return L


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--setting", choices=("table1", "temporal", "scaling"), required=True)
    p.add_argument("--slowmark", default="build/bin/slowmark")
    p.add_argument("--work", default=None, help="folder for recordings and outputs (default /tmp/slowmark_<setting>)")
    p.add_argument("--map-frames", type=int, default=None,
                   help="mapping frames (table1 default 6000; temporal default 0 = one border lap; scaling 2000)")
    p.add_argument("--test-frames", type=int, default=0, help="temporal: frames per test run (0: one border lap)")
    p.add_argument("--scenes", default="small,big", help="temporal: scenes, comma separated")
    p.add_argument("--samples", type=int, default=1)
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--gate", type=float, default=3.0, help="prior gate radius, m")
    p.add_argument("--landmarks", type=int, default=10, help="scaling: random landmarks around the anchor")
    p.add_argument("--permutations", type=int, default=50, help="scaling: random landmark orders")
    p.add_argument("--out", default="docs/results")
    p.add_argument("--images", default="docs/images", help="scaling: where scaling_small.png is copied")
    p.add_argument("--reuse", action="store_true", help="skip stages whose output exists")
    p.add_argument("--define-boxes", type=int, default=5,
                   help="boxes drawn per landmark (one per slice of the mapping run; 1: the paper's single box)")
    a = p.parse_args()
    a.work = a.work or "/tmp/slowmark_" + a.setting
    if a.map_frames is None:
        a.map_frames = {"table1": 6000, "temporal": 0, "scaling": 2000}[a.setting]
    commit = subprocess.run(["git", "describe", "--always", "--dirty"], capture_output=True, text=True).stdout.strip()
    results = {"table1": table1, "temporal": temporal, "scaling": scaling}[a.setting](a)
    doc = {"setting": a.setting, "date": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="minutes"),
           "machine": {"cpu": la.cpu_model(), "nproc": os.cpu_count()},
           "commit": commit,
           "options": vars(a), "results": results, "commands": LOG}
    os.makedirs(a.out, exist_ok=True)
    base = os.path.join(a.out, "localize_" + a.setting)
    with open(base + ".json.tmp", "w") as f:
        json.dump(doc, f, indent=1)
    os.replace(base + ".json.tmp", base + ".json")
    L = ["# Localization: %s setting\n" % a.setting,
         "Run finished %s (UTC), tree at start: %s, machine: %s, nproc %d. Script: `bench/localize_accuracy.py %s`.\n" % (
             doc["date"], doc["commit"], doc["machine"]["cpu"], doc["machine"]["nproc"],
             " ".join(sys.argv[1:]))]
    L += scaling_table(results) if a.setting == "scaling" else table(results)
    L += ["## Commands\n", "```"] + LOG + ["```"]
    with open(base + ".md.tmp", "w") as f:
        f.write("\n".join(L) + "\n")
    os.replace(base + ".md.tmp", base + ".md")
    print("wrote", base + ".md")


if __name__ == "__main__":
    sys.exit(main())
