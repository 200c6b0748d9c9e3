#!/usr/bin/env python3
"""Accuracy beyond the tuned settings (issue 22): does the map say where it holds, are weak
landmarks caught, do the low-confidence flags mark the wrong estimates?

For each scene (small, sim18, big; --scenes) the script simulates a sunny `random` mapping run
with the AprilTag boards (--map-frames, default 1200) and four test runs without them
(--test-frames, default 300): `infield` and `stripes`, each sunny and overcast with moving
objects (--dynamic). Then, for each way of defining the landmarks (--defines):

  drawn   the user's one box per landmark (`landmarks define --frame --box`), simulated with the
          truth box in the frame where the landmark's tag is detected largest (what `--pick`
          writes when the user drags the box around the landmark)
  auto    `landmarks define --auto` for every tag

it labels, trains the detector (boards hidden), maps (`map --prior binary` is not used: the
figures are the landmarks' own), localizes each test run and evaluates it against the truth.
With --offsets it also defines `--offset above|below|left|right` for every tag, maps with
--keep-weak, and tabulates each landmark's verdicts before `localize` against its test median
(target 4).

Per cell it reports, from estimates.csv and the recordings' truth:
  near        test frames within 0.5 m of the mapping path (the mapping run's truth positions)
  near fused  the fused median over those frames (targets: <= 0.4 m sunny, <= 0.6 m overcast)
  flags       of the fused rows off by more than 1.5 m, the share flagged low-confidence
              (target >= 90 %); of those within 0.5 m, the share flagged (target <= 20 %)
  unflagged   the median of the unflagged fused rows against always answering the lawn's centre
              (target: at least 3x better)
  coverage    `map --coverage-only`'s share against the share of near test frames (target:
              within 10 points)

Seeds: --seed (default 900) + small offsets; the development of issue 22 used other seeds.
Results go to docs/results/landmarks_quality.md and .json.

Example:
  python3 bench/landmarks_quality.py --scenes small --work /tmp/lq
"""
import argparse
import shlex
import csv
import datetime
import json
import math
import os
import statistics
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import landmarks_accuracy as la  # noqa: E402  (read_truth, read_rows, define_command, cpu_model)

from bench_common import replacing

LOG = []
SCENE_OFFSET = {"small": 0, "sim18": 10, "big": 20}
# The four test runs, and a sunny grid (an evenly spread subset of the 0.5 m grid): the
# one test whose frames spread over the lawn as its area does, for the coverage target.
TESTS = [("infield", "sunny"), ("infield", "overcast"), ("stripes", "sunny"), ("stripes", "overcast"), ("grid", "sunny")]


def run(cmd, output=None, reuse=False, check=True):
    """Runs cmd; returns {wall_s, cpu_s, peak_mib, code, stderr}, or None when reused."""
    cmd = replacing(cmd)
    if reuse and output and os.path.exists(output):
        return None
    LOG.append(" ".join(cmd))
    print("+", " ".join(cmd), flush=True)
    t0 = time.time()
    p = subprocess.Popen(cmd, stderr=subprocess.PIPE, text=True)
    err = []
    for line in p.stderr:
        sys.stderr.write(line)
        err.append(line)
    _, status, ru = os.wait4(p.pid, 0)
    code = os.waitstatus_to_exitcode(status)
    if code != 0 and check:
        sys.exit("command failed (exit %d): %s" % (code, " ".join(cmd)))
    return {"wall_s": time.time() - t0, "cpu_s": ru.ru_utime + ru.ru_stime, "peak_mib": ru.ru_maxrss / 1024.0,
            "code": code, "stderr": "".join(err)}


def read_frames(rec):
    rows = {}
    with open(os.path.join(rec, "frames.csv")) as f:
        for r in csv.DictReader(f):
            rows[int(r["frame"])] = (float(r["x"]), float(r["y"]))
    return rows


def read_estimates(path):
    out = []
    with open(path) as f:
        for r in csv.DictReader(f):
            out.append({"frame": int(r["frame"]), "estimator": r["estimator"], "x": float(r["x"]), "y": float(r["y"]),
                        "low": r.get("low_confidence", "0") == "1"})
    return out


def path_distance(mapping_xy, xy):
    """Distance (m) from each point of xy to the nearest mapping position."""
    return [min(math.hypot(mx - x, my - y) for mx, my in mapping_xy) for x, y in xy]


def lawn_centre(rec):
    scene = os.path.join(rec, "scene.json")
    if os.path.exists(scene):  # simulated: the centre of the lawn polygon's bounding box
        return box_centre(json.load(open(scene))["lawn"])
    return box_centre(list(read_frames(rec).values()))


def box_centre(points):
    xs, ys = [p[0] for p in points], [p[1] for p in points]
    return (min(xs) + max(xs)) / 2, (min(ys) + max(ys)) / 2


def median(v):
    return statistics.median(v) if v else None


def cell_figures(mapping, test, estimates_csv):
    truth = read_frames(test)
    mapping_xy = list(read_frames(mapping).values())
    frames = sorted(truth)
    dist = dict(zip(frames, path_distance(mapping_xy, [truth[f] for f in frames])))
    near = {f for f in frames if dist[f] <= 0.5}
    cx, cy = lawn_centre(test)
    centre = median([math.hypot(truth[f][0] - cx, truth[f][1] - cy) for f in frames])
    fused = [e for e in read_estimates(estimates_csv) if e["estimator"] == "fused"]
    err = {e["frame"]: math.hypot(e["x"] - truth[e["frame"]][0], e["y"] - truth[e["frame"]][1]) for e in fused}
    low = {e["frame"]: e["low"] for e in fused}
    bad = [f for f in err if err[f] > 1.5]
    good = [f for f in err if err[f] <= 0.5]
    unflagged = [err[f] for f in err if not low[f]]
    landmarks = {}  # per landmark estimator: its median over the frames near the mapping path
    for e in read_estimates(estimates_csv):
        if e["estimator"].startswith("landmark/") and e["frame"] in near:
            landmarks.setdefault(e["estimator"], []).append(
                math.hypot(e["x"] - truth[e["frame"]][0], e["y"] - truth[e["frame"]][1]))
    return {
        "landmark_near": {k: {"rows": len(v), "median_m": median(v)} for k, v in landmarks.items()},
        "frames": len(frames), "near_frames": len(near), "near_share": len(near) / len(frames),
        "fused_rows": len(err), "fused_median_m": median(list(err.values())),
        "near_fused_median_m": median([err[f] for f in err if f in near]),
        "near_fused_rows": sum(f in near for f in err),
        "far_fused_median_m": median([err[f] for f in err if f not in near]),
        "bad_rows": len(bad), "bad_flagged": sum(low[f] for f in bad) / len(bad) if bad else None,
        "good_rows": len(good), "good_flagged": sum(low[f] for f in good) / len(good) if good else None,
        "unflagged_rows": len(unflagged), "unflagged_median_m": median(unflagged),
        "centre_median_m": centre,
    }


def simulate(a, scene, out, opts):
    if not os.path.exists(os.path.join(out, "frames.csv")):
        run([a.slowmark, "-q", "simulate", "--scene", scene, "--samples", str(a.samples), "--out", out, "--force"]
            + opts)


def tag_ids(anchors_csv):
    return sorted({k[0] for k in la.read_rows(anchors_csv, "id")})


def define_one(cmd, landmark, refused):
    """Runs one `landmarks define`. A region that define refuses as unusable is what a user would
    be told too: it is left out (kept in `refused`, {landmark: the verdict line}) and the others go on."""
    r = run(cmd, check=False)
    if r["code"] == 0:
        return
    refusal = [l for l in r["stderr"].splitlines() if "is unusable as a landmark" in l]
    if not refusal:
        sys.exit("command failed (exit %d): %s" % (r["code"], " ".join(cmd)))
    refused[landmark] = refusal[0].split("; nothing was written")[0].replace("slowmark: error: ", "").strip()


def define_drawn(a, mapping, anchors_csv, out, refused):
    truth = la.read_truth(mapping)
    anchors = la.read_rows(anchors_csv, "id")
    if os.path.exists(out):
        os.remove(out)
    for i in sorted({k[1] for k in truth if k[0] == "landmark"}):
        cmd, _ = la.define_command(a.slowmark, mapping, anchors_csv, anchors, truth, i, 1, out)
        if cmd is not None:
            define_one(cmd + ["--force"] if a.force_define else cmd, i, refused)


def define_mode(a, mapping, anchors_csv, out, mode, refused):
    if os.path.exists(out):
        os.remove(out)
    for i in tag_ids(anchors_csv):
        cmd = [a.slowmark, "-q", "landmarks", "define", "--recording", mapping, "--anchors", anchors_csv, "--anchor",
               str(i), "--out", out, "--append"] + (["--auto"] if mode == "auto" else ["--offset", mode])
        if a.force_define or mode not in ("auto",):  # offsets: keep unusable ones, to measure their outcome
            cmd.append("--force")
        define_one(cmd, i, refused)


def learn_and_map(a, mapping, anchors_csv, work, mode, keep_weak):
    os.makedirs(work, exist_ok=True)
    lm = os.path.join(work, "landmarks.json")
    refused_json = os.path.join(work, "define_refused.json")
    if not (a.reuse and os.path.exists(lm)):
        refused = {}
        if mode == "drawn":
            define_drawn(a, mapping, anchors_csv, lm, refused)
        else:
            define_mode(a, mapping, anchors_csv, lm, mode, refused)
        with open(refused_json, "w") as f:
            json.dump(refused, f, indent=1)
    refused = json.load(open(refused_json)) if os.path.exists(refused_json) else {}
    th = ["--threads", str(a.threads)]
    labels = os.path.join(work, "labels.csv")
    r = {"stages": {}, "define_refused": refused}
    if not os.path.exists(lm):
        r["map_failed"] = ["define refused every region"]
        return r, None
    r["stages"]["label"] = run([a.slowmark, "-q", "landmarks", "label", "--recording", mapping, "--anchors",
                                anchors_csv, "--landmarks", lm, "--out", labels], labels, a.reuse)
    det = os.path.join(work, "detector")
    r["stages"]["train"] = run([a.slowmark, "-q", "landmarks", "train", "--recording", mapping, "--labels", labels,
                                "--landmarks", lm, "--anchors", anchors_csv, "--out", det, "--force"] + th,
                               os.path.join(det, "model.json"), a.reuse)
    model = os.path.join(work, "model")
    cmd = [a.slowmark, "-q", "map", "--recording", mapping, "--landmarks", lm, "--detector", det, "--out", model,
           "--force", "--drop-undetected"] + (["--keep-weak"] if keep_weak else []) + a.map_args.split()
    r["stages"]["map"] = run(cmd, os.path.join(model, "model.json"), a.reuse, check=False)
    if not os.path.exists(os.path.join(model, "model.json")):
        r["map_failed"] = (r["stages"]["map"] or {}).get("stderr", "").strip().splitlines()[-1:]
        return r, None
    r["verdicts"] = step_verdicts(lm, labels, det, model)
    manifest = json.load(open(os.path.join(model, "model.json")))
    r["estimators"] = [{k: e.get(k) for k in ("name", "landmark_id", "validation_median_m", "verdict", "reason")}
                       for e in manifest["estimators"]]
    r["dropped"] = manifest["options"].get("dropped_landmarks", [])
    r["coverage"] = manifest.get("coverage", {})
    return r, model


def step_verdicts(landmarks_json, labels_csv, detector, model):
    """{landmark id: {step: verdict}} from what define, label, train and map stored."""
    out = {}
    for spec in json.load(open(landmarks_json))["landmarks"]:
        out.setdefault(spec["id"], {})["define"] = spec.get("defined", {}).get("check", {}).get("verdict")
    check = os.path.splitext(labels_csv)[0] + ".check.json"
    if os.path.exists(check):
        for c in json.load(open(check))["landmarks"]:
            out.setdefault(c["landmark"], {})["label"] = c["verdict"]
    for m in json.load(open(os.path.join(detector, "model.json")))["landmarks"]:
        out.setdefault(m["id"], {})["train"] = m.get("check", {}).get("verdict")
    manifest = json.load(open(os.path.join(model, "model.json")))
    for e in manifest["estimators"]:
        out.setdefault(e["landmark_id"], {})["map"] = e.get("verdict")
    for d in manifest["options"].get("dropped_landmarks", []):
        out.setdefault(d["landmark"], {})["map"] = "dropped"
    return out


def run_scene(a, scene):
    w = os.path.join(a.work, scene)
    os.makedirs(w, exist_ok=True)
    seed = a.seed + SCENE_OFFSET[scene]
    mapping = os.path.join(w, "map_random_sunny")
    simulate(a, scene, mapping, ["--trajectory", "random", "--frames", str(a.map_frames), "--anchors", "on",
                                 "--condition", "sunny", "--seed", str(seed)])
    tests = {}
    for k, (traj, light) in enumerate(TESTS):
        name = "%s_%s" % (traj, light)
        tests[name] = os.path.join(w, "test_" + name)
        simulate(a, scene, tests[name], ["--trajectory", traj, "--frames", str(a.test_frames), "--anchors", "off",
                                         "--condition", light, "--seed", str(seed + 1 + k)]
                 + (["--dynamic"] if light != "sunny" else []))
    anchors = os.path.join(w, "anchors.csv")
    run([a.slowmark, "-q", "anchors", "--recording", mapping, "--out", anchors, "--threads", str(a.threads)], anchors,
        a.reuse)
    cov = os.path.join(w, "coverage")
    run([a.slowmark, "-q", "map", "--coverage-only", "--recording", mapping, "--out", cov, "--force"],
        os.path.join(cov, "coverage.json"), a.reuse)
    result = {"seed": seed, "coverage": json.load(open(os.path.join(cov, "coverage.json"))), "defines": {},
              "offsets": {}}
    modes = [m for m in a.defines.split(",") if m] + (["above", "below", "left", "right"] if a.offsets else [])
    for mode in modes:
        mw = os.path.join(w, mode)
        r, model = learn_and_map(a, mapping, anchors, mw, mode, keep_weak=mode not in ("drawn", "auto"))
        r["tests"] = {}
        for name, test in tests.items():
            if model is None:
                continue
            est = os.path.join(mw, name + ".csv")
            r["tests"][name] = {"localize": run([a.slowmark, "-q", "localize", "--recording", test, "--model", model,
                                                 "--out", est] + a.localize_args.split(), est, a.reuse)}
            metrics = os.path.join(mw, name + "_metrics.json")
            run([a.slowmark, "-q", "evaluate", "--recording", test, "--estimates", est, "--out", metrics],
                metrics, a.reuse)
            r["tests"][name]["metrics"] = json.load(open(metrics))
            r["tests"][name]["figures"] = cell_figures(mapping, test, est)
        (result["defines"] if mode in ("drawn", "auto") else result["offsets"])[mode] = r
    return result


def fmt(v, unit=" m", pct=False):
    if v is None:
        return "-"
    return "%.0f %%" % (100 * v) if pct else "%.2f%s" % (v, unit)


def mark(ok):
    return "" if ok is None else (" ✓" if ok else " ✗")


def tables(results):
    L = ["Targets per cell (✓ met, ✗ not): fused median over the test frames within 0.5 m of the mapping path "
         "<= 0.4 m sunny, <= 0.6 m overcast; of the fused rows off by more than 1.5 m at least 90 % flagged "
         "low-confidence; of those within 0.5 m at most 20 % flagged; the unflagged fused median at least 3x better "
         "than always answering the lawn's centre; the coverage share within 10 points of the share of test frames "
         "within 0.5 m of the mapping path.\n",
         "| scene | define | test | fused median near the path | flagged of > 1.5 m | flagged of <= 0.5 m | "
         "unflagged median | centre guess | centre / unflagged | near frames | coverage share |",
         "|---|---|---|---|---|---|---|---|---|---|---|"]
    for scene, r in results.items():
        share = r["coverage"].get("share")
        for mode, d in r["defines"].items():
            for name, t in d["tests"].items():
                f = t["figures"]
                limit = 0.6 if "overcast" in name else 0.4
                near = f["near_fused_median_m"]
                ratio = f["centre_median_m"] / f["unflagged_median_m"] if f["unflagged_median_m"] else None
                L.append("| %s | %s | %s | %s%s (%d rows) | %s%s of %d | %s%s of %d | %s (%d rows) | %s | %s%s | %d of %d | %s%s |" % (
                    scene, mode, name, fmt(near), mark(None if near is None else near <= limit), f["near_fused_rows"],
                    fmt(f["bad_flagged"], pct=True), mark(None if f["bad_flagged"] is None else f["bad_flagged"] >= 0.9),
                    f["bad_rows"], fmt(f["good_flagged"], pct=True),
                    mark(None if f["good_flagged"] is None else f["good_flagged"] <= 0.2), f["good_rows"],
                    fmt(f["unflagged_median_m"]), f["unflagged_rows"], fmt(f["centre_median_m"]),
                    "%.1f x" % ratio if ratio else "-", mark(ratio >= 3 if ratio else False),
                    f["near_frames"], f["frames"], fmt(share, pct=True),
                    mark(abs(share - f["near_share"]) <= 0.1 if share is not None else None)))
    L.append("")
    L.append("Verdicts before `localize` against the outcome (target 4): each landmark's median error on the "
             "grid test (and, beside it, over the grid frames within 0.5 m of the mapping path, where the map holds: "
             "a grid median above 1 m with a good near-path median is the coverage's doing, not the region's); "
             "flagged = any step said weak or unusable, or map dropped it.\n")
    L.append("| scene | define | landmark | define | label | train | map | grid median (rows) | near the path (rows) "
             "| above 1 m and flagged? |")
    L.append("|---|---|---|---|---|---|---|---|---|---|")
    tally = {}  # (scene, "offsets" or "defines"): [flagged, above 1 m]
    for scene, r in results.items():
        for kind in ("defines", "offsets"):
            for mode, d in r[kind].items():
                grid = d.get("tests", {}).get("grid_sunny", {})
                est = {e["estimator"]: e for e in grid.get("metrics", {}).get("estimators", [])}
                near = grid.get("figures", {}).get("landmark_near", {})
                for lid, v in sorted(d.get("verdicts", {}).items(), key=lambda kv: int(kv[0])):
                    e = est.get("landmark/%s" % lid)
                    m = e["median_m"] if e else None
                    n = near.get("landmark/%s" % lid, {})
                    flagged = any(x in ("weak", "unusable", "dropped") for x in v.values())
                    outcome = "-" if m is None else ("yes ✓" if flagged else "no ✗") if m > 1 else "(below 1 m)"
                    if m is None and flagged:
                        outcome = "flagged, not localized"
                    if m is not None and m > 1:
                        t = tally.setdefault((scene, kind), [0, 0])
                        t[0] += flagged
                        t[1] += 1
                    L.append("| %s | %s | %s | %s | %s | %s | %s | %s | %s | %s |" % (
                        scene, mode, lid, v.get("define") or "-", v.get("label") or "-", v.get("train") or "-",
                        v.get("map") or "-", "%s (%d)" % (fmt(m), e["frames"]) if e else "-",
                        "%s (%d)" % (fmt(n.get("median_m")), n["rows"]) if n else "-", outcome))
                for lid in sorted(d.get("define_refused", {}), key=int):
                    L.append("| %s | %s | %s | unusable (refused) | - | - | - | - | - | flagged, not defined |" % (
                        scene, mode, lid))
    L.append("")
    for (scene, kind), (flagged, above) in sorted(tally.items()):
        L.append("- %s, %s: of the %d localized landmarks with a grid median above 1 m, %d flagged before "
                 "`localize`%s" % (scene, "the offsets (target 4)" if kind == "offsets" else "drawn and auto", above,
                                   flagged, " ✓" if flagged == above else " ✗"))
    L.append("")
    refusals = [(scene, mode, lid, line) for scene, r in results.items()
                for mode, d in list(r["defines"].items()) + list(r["offsets"].items())
                for lid, line in sorted(d.get("define_refused", {}).items(), key=lambda kv: int(kv[0]))]
    if refusals:
        L.append("Regions `landmarks define` refused (without --force, as a user would see them; the other "
                 "landmarks go on):\n")
        for scene, mode, lid, line in refusals:
            L.append("- %s, %s, landmark %s: %s" % (scene, mode, lid,
                                                    line.split("; nothing was written")[0].replace("slowmark: error: ", "")))
        L.append("")
    L.append("Why the coverage target is judged on the grid test: the share of the lawn within 0.5 m of the "
             "mapping path predicts the share of a test run's frames there only when those frames spread over the "
             "lawn as its area does. The grid test's positions do; a 300-frame infield or stripes run covers one part "
             "of the lawn, and its share of frames near the path says where it drove, not how much of the lawn the "
             "map holds.\n")
    L.append("Verdicts of `map` per landmark (weak ones are dropped; the offsets run with --keep-weak):\n")
    L.append("| scene | define | landmark | validation median | verdict | reason |")
    L.append("|---|---|---|---|---|---|")
    for scene, r in results.items():
        for mode, d in list(r["defines"].items()) + list(r["offsets"].items()):
            for e in d.get("estimators", []):
                L.append("| %s | %s | %s | %s | %s | %s |" % (scene, mode, e["name"], fmt(e["validation_median_m"]),
                                                             e.get("verdict") or "-", e.get("reason") or ""))
            for x in d.get("dropped", []):
                L.append("| %s | %s | landmark/%d | %s | dropped | %s |" % (
                    scene, mode, x["landmark"], fmt(x.get("validation_median_m")), x.get("reason", "")))
            if d.get("map_failed"):
                L.append("| %s | %s | - | - | map failed | %s |" % (scene, mode, " ".join(d["map_failed"])))
    L.append("")
    return L


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--slowmark", default="build/bin/slowmark")
    p.add_argument("--work", default="/tmp/slowmark_landmarks_quality")
    p.add_argument("--scenes", default="small,sim18,big")
    p.add_argument("--defines", default="drawn,auto")
    p.add_argument("--offsets", action="store_true", help="also --offset above|below|left|right (target 4)")
    p.add_argument("--map-frames", type=int, default=1200)
    p.add_argument("--test-frames", type=int, default=300)
    p.add_argument("--seed", type=int, default=900)
    p.add_argument("--samples", type=int, default=1)
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--force-define", action="store_true", help="pass --force to define (keep unusable regions)")
    p.add_argument("--out", default="docs/results")
    p.add_argument("--reuse", action="store_true", help="skip stages whose output exists")
    p.add_argument("--localize-args", default="", metavar="ARGS",
                   help="more arguments for every `slowmark localize`, e.g. --max-expected-error 1.5")
    p.add_argument("--map-args", default="", metavar="ARGS",
                   help="more arguments for every `slowmark map`, e.g. --view-normalization local")
    p.add_argument("--render", metavar="JSON", help="only write the page again from a results JSON of this script")
    a = p.parse_args()
    if a.render:
        doc = json.load(open(a.render))
        global LOG
        LOG = doc.get("commands", [])
        argv = [sys.argv[0]]
        for k in ("scenes", "defines", "seed"):
            if k in doc["options"]:
                argv += ["--" + k, str(doc["options"][k])]
        sys.argv = argv
        a.work = doc["options"].get("work", a.work)
        a.slowmark = doc["options"].get("slowmark", a.slowmark)
        write_results(a, doc["commit"], doc["results"], doc["date"])
        return
    commit = subprocess.run(["git", "describe", "--always", "--dirty"], capture_output=True, text=True).stdout.strip()
    results = {}
    for scene in a.scenes.split(","):  # the page is rewritten after each scene: a long run shows what it has
        results[scene] = run_scene(a, scene)
        write_results(a, commit, results)


def reproduce_command():
    """This run's command line without the machine's paths (--slowmark, --work, --out, --reuse)."""
    args, skip = [], False
    for x in sys.argv[1:]:
        if skip:
            skip = False
            continue
        if x in ("--slowmark", "--work", "--out"):
            skip = True
            continue
        if x != "--reuse":
            args.append(x)
    return "python3 bench/landmarks_quality.py " + " ".join(shlex.quote(x) for x in args)


def write_results(a, commit, results, date=None):
    def portable(text):  # the work folder and the binary by role, not by this machine's paths
        for path, role in ((a.work, "WORK"), (a.slowmark, "slowmark")):
            text = text.replace(path, role)
        return text
    options = {k: v for k, v in vars(a).items() if k not in ("slowmark", "work", "out", "render")}
    doc = {"date": date or datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="minutes"),
           "machine": {"cpu": la.cpu_model(), "nproc": os.cpu_count()}, "commit": commit,
           "options": options, "results": json.loads(portable(json.dumps(results, default=str))),
           "commands": [portable(c) for c in LOG]}
    os.makedirs(a.out, exist_ok=True)
    base = os.path.join(a.out, "landmarks_quality")
    with open(base + ".json.tmp", "w") as f:
        json.dump(doc, f, indent=1, default=str)
    os.replace(base + ".json.tmp", base + ".json")
    L = ["# Accuracy beyond the tuned settings\n",
         "Measured %s (UTC) at %s on %s (%d cores), scenes %s. Reproduce with `%s` (the binary built by "
         "./setup.sh; recordings and models go to --work).\n" % (
             doc["date"], commit, doc["machine"]["cpu"], doc["machine"]["nproc"], ", ".join(results),
             reproduce_command())]
    L += tables(results)
    with open(base + ".md.tmp", "w") as f:
        f.write("\n".join(L) + "\n")
    os.replace(base + ".md.tmp", base + ".md")
    print("wrote", base + ".md", flush=True)


if __name__ == "__main__":
    sys.exit(main())
