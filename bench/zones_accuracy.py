#!/usr/bin/env python3
"""Zone recognition on the big garden (issue 27, ICRA 2007 Table I): accuracy after interactive
learning, the zone-grid scaling, and the speed benchmarks.

  learn   `simulate --scene big --trajectory random` (sunny, --seed), then `zones learn` with the
          oracle answers of its zone column (an owner who answers truthfully), a localization
          every --every frames
  test    another seed (--seed + 1) and another light (overcast), the same continuous random
          trajectory kind; `zones eval` localizes every frame: correct / wrong / no decision
          (targets: >= 85 % correct, <= 1 % wrong, <= 60 answers asked for)
  test2   the same model on a second test recording (--seed + 2, overcast): correct / wrong / no
          decision again, so that nothing is judged on one test seed alone
  grid    the same two runs with `--zone-grid 5x4` (20 cells named c1r1..c5r4), learned and
          tested the same way: correct, wrong and no decision with at least 20 zones
  speed   bench/zones_bench.cpp (Google Benchmark, one core): nearest-word search against the
          number of words, tree against linear (plotted into docs/images/zones_search.svg),
          one image's localization and a whole decision at 1440 x 240 (target <= 30 ms)

Results go to docs/results/zones.md and .json. Example:
  python3 bench/zones_accuracy.py --work /tmp/zones_bench
"""
import argparse
import csv
import datetime
import json
import os
import re
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import landmarks_accuracy as la  # noqa: E402  (cpu_model)

from bench_common import replacing

LOG = []


def run(cmd, output=None, reuse=False, env=None):
    """Runs cmd, returns (stdout, wall seconds); skipped (None, 0) when reuse and output exist."""
    cmd = replacing(cmd)
    if reuse and output and os.path.exists(output):
        LOG.append(" ".join(cmd) + "   # output kept from an earlier run (--reuse)")
        return None, 0.0
    LOG.append(" ".join(cmd))
    print("+", " ".join(cmd), flush=True)
    t0 = time.time()
    p = subprocess.run(cmd, stdout=subprocess.PIPE, text=True, env=env)
    sys.stdout.write(p.stdout)
    if p.returncode != 0:
        sys.exit("command failed (exit %d): %s" % (p.returncode, " ".join(cmd)))
    return p.stdout, time.time() - t0


def simulate(a, out, seed, condition, grid=None):
    cmd = [a.slowmark, "simulate", "--scene", "big", "--trajectory", "random", "--frames", a.frames,
           "--seed", seed, "--condition", condition, "--samples", a.samples, "--frame-rate", a.frame_rate, "--out", out]
    if grid:
        cmd += ["--zone-grid", grid]
    run(cmd, out, a.reuse)


def answers(learn_stdout, model):
    """Answers asked for, from the learn run's output, or from the model's learning record."""
    if learn_stdout:
        m = re.search(r"answers asked for: (\d+) \(zone names given; plus (\d+) confirmations\)", learn_stdout)
        return int(m.group(1)), int(m.group(2))
    runs = json.load(open(os.path.join(model, "model.json")))["learning"]["runs"]
    return runs[-1]["answers"], runs[-1]["confirmed"]


def score(results_csv):
    rows = list(csv.DictReader(open(results_csv)))
    rows = [r for r in rows if r["truth"]]
    n = len(rows)
    correct = sum(r["predicted"] == r["truth"] for r in rows)
    undecided = sum(r["predicted"] == "" for r in rows)
    images = sum(int(r["images_used"]) for r in rows) / max(1, n)
    return {"frames": n, "zones": len({r["truth"] for r in rows}), "correct": correct, "wrong": n - correct - undecided,
            "undecided": undecided, "correct_pct": 100.0 * correct / max(1, n),
            "wrong_pct": 100.0 * (n - correct - undecided) / max(1, n), "undecided_pct": 100.0 * undecided / max(1, n),
            "mean_images": images}


def experiment(a, name, grid=None):
    w = os.path.join(a.work, name)
    os.makedirs(w, exist_ok=True)
    learn_rec, test_rec = os.path.join(w, "learn"), os.path.join(w, "test")
    simulate(a, learn_rec, a.seed, "sunny", grid)
    simulate(a, test_rec, a.seed + 1, "overcast", grid)
    model = os.path.join(w, "model")
    out, learn_s = run([a.slowmark, "zones", "learn", "--recording", learn_rec, "--out", model, "--every", a.every],
                       model, a.reuse)
    asked, confirmed = answers(out, model)
    results = os.path.join(w, "results.csv")
    out, eval_s = run([a.slowmark, "zones", "eval", "--recording", test_rec, "--model", model, "--out", results,
                       "--matrix", os.path.join(w, "matrix.csv")], results, a.reuse)
    r = score(results)
    r.update({"answers": asked, "confirmations": confirmed, "learn_s": learn_s, "eval_s": eval_s,
              "matrix": open(os.path.join(w, "matrix.csv")).read(), "model_words": json.load(
                  open(os.path.join(model, "model.json")))["spaces"]})
    return r, learn_rec, test_rec, model


def second_test(a, model):
    """The big model on a second test recording (seed + 2, overcast): a check that nothing was tuned
    to the first test seed alone."""
    w = os.path.join(a.work, "big")
    rec = os.path.join(w, "test2")
    simulate(a, rec, a.seed + 2, "overcast")
    results = os.path.join(w, "results_test2.csv")
    run([a.slowmark, "zones", "eval", "--recording", rec, "--model", model, "--out", results,
         "--matrix", os.path.join(w, "matrix_test2.csv")], results, a.reuse)
    r = score(results)
    r["matrix"] = open(os.path.join(w, "matrix_test2.csv")).read()
    return r


def speed(a, test_rec, model):
    env = dict(os.environ, ZONES_BENCH_RECORDING=test_rec, ZONES_BENCH_MODEL=model)
    out_json = os.path.join(a.work, "zones_bench.json")
    run(["taskset", "-c", "0", a.bench, "--benchmark_format=json", "--benchmark_out=" + out_json,
         "--benchmark_out_format=json", "--benchmark_min_time=" + a.min_time], out_json, a.reuse, env=env)
    return json.load(open(out_json))["benchmarks"]


def search_svg(rows, path):
    """Log-log plot of search time against words: tree and linear, SIFT and hue."""
    import math
    W, H, L, B = 640, 420, 70, 50
    xs = [math.log10(r["words"]) for r in rows]
    ys = [math.log10(max(r["us"], 1e-3)) for r in rows]
    x0, x1, y0, y1 = min(xs), max(xs), math.floor(min(ys)), math.ceil(max(ys))
    X = lambda v: L + (v - x0) / (x1 - x0) * (W - L - 20)  # noqa: E731
    Y = lambda v: H - B - (v - y0) / max(1e-9, y1 - y0) * (H - B - 30)  # noqa: E731
    s = ['<svg xmlns="http://www.w3.org/2000/svg" width="%d" height="%d" font-family="sans-serif" font-size="12">' % (W, H),
         '<rect width="100%" height="100%" fill="white"/>',
         '<text x="%d" y="18">Nearest-word search, one core: time per query against dictionary size</text>' % L]
    for e in range(int(x0), int(x1) + 1):
        s.append('<line x1="%.1f" y1="%d" x2="%.1f" y2="%d" stroke="#ddd"/>' % (X(e), 30, X(e), H - B))
        s.append('<text x="%.1f" y="%d" text-anchor="middle">10^%d</text>' % (X(e), H - B + 18, e))
    for e in range(int(y0), int(y1) + 1):
        s.append('<line x1="%d" y1="%.1f" x2="%d" y2="%.1f" stroke="#ddd"/>' % (L, Y(e), W - 20, Y(e)))
        s.append('<text x="%d" y="%.1f" text-anchor="end">%g µs</text>' % (L - 6, Y(e) + 4, 10 ** e))
    s.append('<text x="%d" y="%d" text-anchor="middle">words in the dictionary</text>' % ((W + L) // 2, H - 12))
    colours = {("tree", "sift"): "#c0392b", ("linear", "sift"): "#e6a29b", ("forest", "sift"): "#7b241c",
               ("tree", "hue"): "#1f5fa8", ("linear", "hue"): "#9bb8e0", ("forest", "hue"): "#0b2e59"}
    for i, (key, colour) in enumerate(colours.items()):
        pts = sorted((math.log10(r["words"]), math.log10(max(r["us"], 1e-3))) for r in rows
                     if (r["method"], r["space"]) == key)
        if not pts:
            continue
        s.append('<polyline fill="none" stroke="%s" stroke-width="2" points="%s"/>' % (
            colour, " ".join("%.1f,%.1f" % (X(x), Y(y)) for x, y in pts)))
        s.append('<text x="%d" y="%d" fill="%s">%s, %s</text>' % (L + 10, 40 + 16 * i, colour, key[0], key[1]))
    s.append("</svg>")
    with open(path, "w") as f:
        f.write("\n".join(s) + "\n")


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--slowmark", default="build/bin/slowmark")
    p.add_argument("--bench", default="build/bin/zones_bench")
    p.add_argument("--work", default="/tmp/slowmark_zones")
    p.add_argument("--frames", type=int, default=1500, help="frames per recording")
    p.add_argument("--frame-rate", type=float, default=1.0,
                   help="Hz: at 1 Hz the random traversal (0.35 m/s) drives 0.35 m per frame and about 500 m in "
                        "1500 frames, enough to visit every zone of big (at 5 Hz it stays in two)")
    p.add_argument("--seed", type=int, default=11)
    p.add_argument("--samples", type=int, default=1)
    p.add_argument("--every", type=int, default=10, help="zones learn: a localization every this many frames")
    p.add_argument("--grid", default="5x4")
    p.add_argument("--skip-grid", action="store_true")
    p.add_argument("--skip-speed", action="store_true")
    p.add_argument("--skip-second-test", action="store_true", help="skip the second test seed (--seed + 2)")
    p.add_argument("--min-time", default="0.2", help="Google Benchmark --benchmark_min_time, s")
    p.add_argument("--out", default="docs/results")
    p.add_argument("--images", default="docs/images")
    p.add_argument("--reuse", action="store_true", help="skip stages whose output exists")
    a = p.parse_args()
    commit = subprocess.run(["git", "describe", "--always", "--dirty"], capture_output=True, text=True).stdout.strip()
    big, _, test_rec, model = experiment(a, "big")
    second = None if a.skip_second_test else second_test(a, model)
    grid = None if a.skip_grid else experiment(a, "grid", a.grid)[0]
    bench_json = os.path.join(a.work, "zones_bench.json")
    load = None if (a.reuse and os.path.exists(bench_json)) else os.getloadavg()[0]
    bench = [] if a.skip_speed else speed(a, test_rec, model)
    search = []
    for b in bench:
        m = re.match(r"BM_WordSearch/(tree|linear|forest)/(\d+)/(\d+)", b["name"])
        if m:
            search.append({"method": m.group(1), "space": ["sift", "hue", "grey"][int(m.group(2))],
                           "words": int(m.group(3)), "us": b["real_time"], "found": b.get("found"),
                           "recall": b.get("recall")})
    cost = {b["name"]: b for b in bench if not b["name"].startswith("BM_WordSearch")}
    if search:
        os.makedirs(a.images, exist_ok=True)
        search_svg(search, os.path.join(a.images, "zones_search.svg"))
    doc = {"date": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="minutes"),
           "machine": {"cpu": la.cpu_model(), "nproc": os.cpu_count()}, "commit": commit, "options": vars(a),
           "big": big, "second_test": second, "grid": grid, "search": search, "cost": cost, "load_average": load, "commands": LOG}
    os.makedirs(a.out, exist_ok=True)
    base = os.path.join(a.out, "zones")
    with open(base + ".json.tmp", "w") as f:
        f.write(json.dumps(doc, indent=1).replace(os.path.abspath(a.work), "out/zones").replace(a.work, "out/zones"))
    os.replace(base + ".json.tmp", base + ".json")
    with open(base + ".md.tmp", "w") as f:
        # The work folder by role, not by this machine's path (as the command a reader runs).
        f.write(markdown(doc, a).replace(os.path.abspath(a.work), "out/zones").replace(a.work, "out/zones") + "\n")
    os.replace(base + ".md.tmp", base + ".md")
    print("wrote", base + ".md")


def portable_args(argv):
    """The command line without --reuse, with --work as out/zones."""
    out, skip = [], False
    for i, x in enumerate(argv):
        if skip:
            skip = False
            continue
        if x == "--work":
            out += ["--work", "out/zones"]
            skip = True
        elif x.startswith("--work="):
            out.append("--work=out/zones")
        elif x != "--reuse":
            out.append(x)
    return " ".join(out)


def verdict(ok):
    return "met" if ok else "**not met**"


def markdown(d, a):
    b, g = d["big"], d["grid"]
    L = ["# Zones: bag-of-words zone recognition (issue 27)\n",
         "Run finished %s (UTC), tree at start: %s, machine: %s, nproc %d. Command: `python3 bench/zones_accuracy.py %s`.\n"
         % (d["date"], d["commit"], d["machine"]["cpu"], d["machine"]["nproc"], portable_args(sys.argv[1:])),
         "Learning: `big`, random trajectory at %g Hz, %d frames, seed %d, sunny; oracle answers from the zone column, a "
         "localization every %d frames. Test: seed %d, overcast, random trajectory (continuous), %d frames, every frame "
         "localized (this frame and up to 9 next ones). Rendered with `--samples %d`.\n"
         % (a.frame_rate, a.frames, a.seed, a.every, a.seed + 1, a.frames, a.samples),
         "## Accuracy on `big` (%d zones)\n" % b["zones"],
         "| figure | measured | target | verdict |", "|---|---|---|---|",
         "| correct | %.1f %% (%d of %d) | >= 85 %% | %s |" % (b["correct_pct"], b["correct"], b["frames"], verdict(b["correct_pct"] >= 85)),
         "| wrong | %.1f %% (%d) | <= 1 %% | %s |" % (b["wrong_pct"], b["wrong"], verdict(b["wrong_pct"] <= 1)),
         "| no decision | %.1f %% (%d) | | |" % (b["undecided_pct"], b["undecided"]),
         "| answers asked for (zone names given) | %d (and %d confirmations) | <= 60 | %s |" % (
             b["answers"], b["confirmations"], verdict(b["answers"] <= 60)),
         "| images per localization | %.2f | <= 10 | |" % b["mean_images"], "",
         "Confusion matrix (rows: truth; last column: no decision):\n", "```", b["matrix"].strip(), "```\n"]
    t2 = d.get("second_test")
    if t2:
        L += ["### The same model on a second test seed (%d, overcast, %d zones)\n" % (a.seed + 2, t2["zones"]),
              "| figure | measured | target | verdict |", "|---|---|---|---|",
              "| correct | %.1f %% (%d of %d) | >= 85 %% | %s |" % (t2["correct_pct"], t2["correct"], t2["frames"],
                                                              verdict(t2["correct_pct"] >= 85)),
              "| wrong | %.1f %% (%d) | <= 1 %% | %s |" % (t2["wrong_pct"], t2["wrong"], verdict(t2["wrong_pct"] <= 1)),
              "| no decision | %.1f %% (%d) | | |" % (t2["undecided_pct"], t2["undecided"]), "",
              "```", t2["matrix"].strip(), "```\n"]
    if not g:
        L += ["## Scaling: `--zone-grid %s`\n" % a.grid, "Not run (`--skip-grid`).\n"]
    if g:
        L += ["## Scaling: `--zone-grid %s` (%d zones with frames in the test run)\n" % (a.grid, g["zones"]),
              "| correct | wrong | no decision | answers asked for |", "|---|---|---|---|",
              "| %.1f %% | %.1f %% | %.1f %% | %d |\n" % (g["correct_pct"], g["wrong_pct"], g["undecided_pct"], g["answers"])]
    if d["search"]:
        L += ["## Nearest-word search (one core)\n",
              "Words: real features of 40 frames of the test run, copied with a small jitter up to the dictionary "
              "size; queries: features of 10 other frames; radius: the model's threshold (bench/zones_bench.cpp). "
              "The tree and the linear scan return the same word (exact); the forest (randomized k-d trees, the "
              "model's search options) is approximate: its recall is the share of the first 200 queries with a word "
              "within the radius for which it answers the exact word.\n",
              "![search time](../images/zones_search.svg)\n",
              "| space | words | tree, µs | linear, µs | tree speed-up | forest, µs | forest speed-up | forest recall "
              "| queries with a word |", "|---|---|---|---|---|---|---|---|---|"]
        for space in ("sift", "hue"):
            for n in sorted({r["words"] for r in d["search"]}):
                pick = lambda m: [r for r in d["search"] if r["space"] == space and r["words"] == n and r["method"] == m]  # noqa: E731
                t, lin, fo = pick("tree"), pick("linear"), pick("forest")
                if t and lin:
                    forest = ("%.2f | %.0fx | %.1f %%" % (fo[0]["us"], lin[0]["us"] / max(fo[0]["us"], 1e-9),
                                                         100 * (fo[0]["recall"] or 0)) if fo else "| |")
                    L.append("| %s | %d | %.2f | %.1f | %.0fx | %s | %.0f %% |" % (
                        space, n, t[0]["us"], lin[0]["us"], lin[0]["us"] / max(t[0]["us"], 1e-9), forest,
                        100 * (t[0]["found"] or 0)))
        L.append("")
    if d["cost"]:
        one = d["cost"].get("BM_LocalizeOneImage/0", {})
        one_exact = d["cost"].get("BM_LocalizeOneImage/1", {})
        whole = d["cost"].get("BM_WholeDecision", {})
        load = d.get("load_average")
        L += ["## Localization cost (one core, 1440 x 240)\n",
              ("Load average when the benchmarks started: %.1f on %d cores (other work shares the machine, so the "
               "wall times are upper bounds). " % (load, d["machine"]["nproc"]) if load is not None else
               "Benchmark output kept from an earlier run (--reuse); its load was not recorded. ") +
              "The image is in memory (decoding excluded). The benchmark runs pinned to one core (`taskset -c 0`); "
              "its CPU time is the time that core spent on it (all threads), its wall time includes the waits for "
              "the other work on that core. The verdict is on the CPU time, the cost on one core of its own.\n",
              "| benchmark | wall time | CPU time | target | verdict |", "|---|---|---|---|---|"]
        row = lambda name, b, target="", ok=None: "| %s | %.1f ms | %.1f ms | %s | %s |" % (  # noqa: E731
            name, b["real_time"], b["cpu_time"], target, "" if ok is None else verdict(ok))
        if one:
            L.append(row("one image (features, words, first-level votes; %s)" % one.get("label", "").split(", ", 1)[-1],
                         one, "<= 30 ms", one["cpu_time"] <= 30))
        if one_exact:
            L.append(row("one image, the same words with the exact search (the index before the forest)", one_exact))
        if whole:
            L.append(row("a whole decision (%.1f images on average, at most 10)" % whole.get("images", 0), whole))
        feats = d["cost"].get("BM_ExtractFeatures")
        if feats:
            L.append(row("of one image: the features (%.0f SIFT keypoints)" % feats.get("sift_features", 0), feats))
        for i, space in enumerate(("sift", "hue", "grey")):
            for j in (0, 1):
                f = d["cost"].get("BM_FindWords/%d/%d" % (i, j))
                if f:
                    L.append(row("of one image: the %s word lookup (%s)" % (space, f.get("label", "").split(", ", 1)[-1]), f))
        L.append("")
    L += ["## Commands\n", "```"] + d["commands"] + ["```"]
    return "\n".join(L)


if __name__ == "__main__":
    main()
