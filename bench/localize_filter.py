#!/usr/bin/env python3
"""The temporal filter against the fused estimate and odometry alone (issue 26).

One model, as `slowmark demo` builds it on the `small` garden (a 1500-frame random mapping run
with the AprilTag boards, three landmarks, landmark-SFA with the binary-code prior), then test
runs that a mower drives, without the boards:

  continuous  `stripes` and `random` test runs of --frames frames on each of --seeds, with the
              simulator's odometry ("1x drift") and with its error tripled ("3x drift": every
              odometry increment's deviation from the truth increment, in the robot frame, is
              multiplied by 3 and the odometry integrated again from its first pose; the
              simulator's scale error, distance and heading noise and heading drift all triple).
  kidnap      --kidnaps recordings made of two test runs: the first part of one, then a later
              part of another, with the odometry of the second part re-anchored so that it goes
              on smoothly from the first: the robot jumps several metres and turns, and nothing in
              the odometry explains it. Each case has its own cut points and filter seed.

Every test recording goes through `slowmark localize --filter` (rows `fused`, `landmark/<id>` and
`filtered`, online) and `slowmark evaluate`. "Odometry alone" is the odometry integrated from
the first true pose. Rows: filtered over all frames, filtered on the frames that have a fused
estimate, fused (those frames), odometry alone (all frames). The filter's time per frame is the
Google Benchmark bench/localize_filter_bench.cpp (--filter-bench); localize --filter's frames/s
is timed on the continuous runs.

Example:
  python3 bench/localize_filter.py --slowmark build/bin/slowmark --work out/filter \
      --filter-bench build/bin/localize_filter_bench --out docs/results
"""
import argparse
import csv
import datetime
import json
import math
import os
import platform
import shutil
import statistics
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from bench_common import replacing  # noqa: E402

LOG = []


def run(cmd):
    cmd = replacing(cmd)
    LOG.append(" ".join(cmd))
    print("+", " ".join(cmd), flush=True)
    t0 = time.time()
    subprocess.run(cmd, check=True)
    return time.time() - t0


# --- poses (x, y, yaw) -----------------------------------------------------------------------

def wrap(a):
    return math.atan2(math.sin(a), math.cos(a))


def relative(a, b):
    """b in the frame of a."""
    dx, dy = b[0] - a[0], b[1] - a[1]
    c, s = math.cos(a[2]), math.sin(a[2])
    return (c * dx + s * dy, -s * dx + c * dy, wrap(b[2] - a[2]))


def compose(a, d):
    c, s = math.cos(a[2]), math.sin(a[2])
    return (a[0] + c * d[0] - s * d[1], a[1] + s * d[0] + c * d[1], wrap(a[2] + d[2]))


# --- recordings ------------------------------------------------------------------------------

def read_frames(rec):
    with open(os.path.join(rec, "frames.csv")) as f:
        reader = csv.DictReader(f)
        return reader.fieldnames, list(reader)


def pose(row, prefix=""):
    return tuple(float(row[prefix + k]) for k in ("x", "y", "yaw"))


def set_odom(row, p):
    row["odom_x"], row["odom_y"], row["odom_yaw"] = ("%.6f" % p[0], "%.6f" % p[1], "%.6f" % p[2])


def write_variant(dst, sources, fields, rows):
    """A recording folder whose images are those of `sources` (name -> recording folder) via
    symbolic links; rows' image paths must start with a source name."""
    if os.path.exists(dst):
        shutil.rmtree(dst)
    os.makedirs(dst)
    first = next(iter(sources.values()))
    shutil.copy(os.path.join(first, "recording.json"), dst)
    for name, src in sources.items():
        os.symlink(os.path.abspath(os.path.join(src, "images")), os.path.join(dst, name))
    with open(os.path.join(dst, "frames.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=fields, lineterminator="\n")
        w.writeheader()
        w.writerows(rows)


def relinked(row, name):
    row = dict(row)
    row["image"] = name + "/" + row["image"].split("/", 1)[1]
    return row


def triple_drift(src, dst, factor=3.0):
    fields, rows = read_frames(src)
    out = [relinked(rows[0], "images")]
    odom = pose(rows[0], "odom_")
    for prev, cur in zip(rows, rows[1:]):
        t = relative(pose(prev), pose(cur))
        o = relative(pose(prev, "odom_"), pose(cur, "odom_"))
        odom = compose(odom, tuple(ti + factor * (oi - ti) for ti, oi in zip(t, o)))
        row = relinked(cur, "images")
        set_odom(row, odom)
        out.append(row)
    write_variant(dst, {"images": src}, fields, out)


def kidnap(src_a, cut_a, src_b, cut_b, length_b, dst):
    """Frames [0, cut_a) of a, then [cut_b, cut_b + length_b) of b, b's odometry re-anchored."""
    fields, a = read_frames(src_a)
    _, b = read_frames(src_b)
    rows = [relinked(r, "a") for r in a[:cut_a]]
    step = relative(pose(a[cut_a - 2], "odom_"), pose(a[cut_a - 1], "odom_"))
    anchor = compose(pose(a[cut_a - 1], "odom_"), step)
    for r in b[cut_b:cut_b + length_b]:
        row = relinked(r, "b")
        set_odom(row, compose(anchor, relative(pose(b[cut_b], "odom_"), pose(r, "odom_"))))
        rows.append(row)
    dt = float(a[1]["t"]) - float(a[0]["t"])
    for k, row in enumerate(rows):
        row["frame"], row["t"] = str(k), "%.6f" % (k * dt)
    write_variant(dst, {"a": src_a, "b": src_b}, fields, rows)
    return cut_a  # the first frame after the jump


# --- figures ---------------------------------------------------------------------------------

def read_estimates(path):
    out = {}
    with open(path) as f:
        for r in csv.DictReader(f):
            out.setdefault(r["estimator"], {})[int(r["frame"])] = (float(r["x"]), float(r["y"]))
    return out


def errors(est, truth, frames):
    return [math.hypot(est[k][0] - truth[k][0], est[k][1] - truth[k][1]) for k in frames if k in est]


def odometry_alone(rows):
    truth0, odom0 = pose(rows[0]), pose(rows[0], "odom_")
    return {int(r["frame"]): compose(truth0, relative(odom0, pose(r, "odom_")))[:2] for r in rows}


def figures(errs, total):
    if not errs:
        return {"frames": 0, "share": 0.0}
    s = sorted(errs)
    p90 = s[min(len(s) - 1, int(math.ceil(0.9 * len(s))) - 1)]
    return {"frames": len(errs), "share": len(errs) / total, "median_m": statistics.median(s),
            "mean_m": statistics.mean(s), "p90_m": p90}


def evaluate_run(a, rec, est_path):
    run([a.slowmark, "evaluate", "--recording", rec, "--estimates", est_path,
         "--out", est_path.replace(".csv", "_metrics.json"), "--force"])
    _, rows = read_frames(rec)
    truth = {int(r["frame"]): pose(r)[:2] for r in rows}
    est = read_estimates(est_path)
    fused, filtered = est.get("fused", {}), est.get("filtered", {})
    n = len(rows)
    return {
        "filtered": figures(errors(filtered, truth, truth.keys()), n),
        "filtered_on_fused_frames": figures(errors(filtered, truth, fused.keys()), n),
        "fused": figures(errors(fused, truth, fused.keys()), n),
        "odometry": figures(errors(odometry_alone(rows), truth, truth.keys()), n),
    }


def recovery_frames(est_path, rec, jump, radius=0.5):
    """Frames after the jump until the filtered estimate is within radius of the truth and stays
    there for 10 frames; None when it never does."""
    _, rows = read_frames(rec)
    truth = {int(r["frame"]): pose(r)[:2] for r in rows}
    filtered = read_estimates(est_path).get("filtered", {})
    def error(k):
        return math.hypot(filtered[k][0] - truth[k][0], filtered[k][1] - truth[k][1]) if k in filtered else 1e9

    before = statistics.median(error(k) for k in range(max(0, jump - 10), jump))
    ok = [error(k) < radius for k in range(jump, len(rows))]
    for i in range(len(ok)):
        if all(ok[i:i + 10]):
            return i, before
    return None, before


# --- stages ----------------------------------------------------------------------------------

def build_model(a):
    demo = os.path.join(a.work, "demo")
    if not os.path.exists(os.path.join(demo, "model", "model.json")):
        run([a.slowmark, "demo", "--out", demo, "--seed", str(a.model_seed), "--samples", "1",
             "--test-trajectory", "stripes", "--test-frames", "400"])
    return demo


def simulate(a, trajectory, seed):
    rec = os.path.join(a.work, "runs", "%s_%d" % (trajectory, seed))
    if not os.path.exists(os.path.join(rec, "frames.csv")):
        run([a.slowmark, "simulate", "--scene", "small", "--trajectory", trajectory, "--frames", str(a.frames),
             "--anchors", "off", "--seed", str(seed), "--samples", "1", "--out", rec])
    return rec


def localize(a, model, rec, out, seed=1):
    if a.reuse and os.path.exists(out):
        return None  # timed only when run
    # --force: a second run into the same --work replaces its estimates (the model may be new).
    wall = run([a.slowmark, "-q", "localize", "--recording", rec, "--model", model, "--out", out, "--filter",
                "--filter-seed", str(seed), "--force"])
    return wall


def continuous(a, model):
    results = []
    for trajectory in ("stripes", "random"):
        for seed in a.seeds:
            rec = simulate(a, trajectory, seed)
            for drift in (1, 3):
                r = rec
                if drift != 1:
                    r = rec + "_drift%d" % drift
                    triple_drift(rec, r, drift)
                est = r + "_estimates.csv"
                wall = localize(a, model, r, est)
                frames = len(read_frames(r)[1])
                results.append({"trajectory": trajectory, "seed": seed, "drift": drift, "frames": frames,
                                "localize_fps": frames / wall if wall else None,
                                **evaluate_run(a, r, est)})
    return results


def kidnaps(a, model):
    runs = [simulate(a, t, s) for t in ("stripes", "random") for s in a.seeds]
    out = []
    for i in range(a.kidnaps):
        src_a, src_b = runs[i % len(runs)], runs[(i + 1) % len(runs)]
        cut_a, cut_b = 120 + 17 * i, 60 + 23 * i
        rec = os.path.join(a.work, "kidnap", "case_%02d" % i)
        jump = kidnap(src_a, cut_a, src_b, cut_b, 150, rec)
        _, rows = read_frames(rec)
        before, after = pose(rows[jump - 1]), pose(rows[jump])
        est = rec + "_estimates.csv"
        localize(a, model, rec, est, seed=100 + i)
        recovered, error_before = recovery_frames(est, rec, jump)
        out.append({"case": i, "a": os.path.basename(src_a), "b": os.path.basename(src_b), "cut_a": cut_a,
                    "cut_b": cut_b, "jump_m": math.hypot(after[0] - before[0], after[1] - before[1]),
                    "turn_rad": abs(wrap(after[2] - before[2])), "filter_seed": 100 + i,
                    "recovery_frames": recovered, "error_before_jump_m": error_before})
    return out


def filter_speed(a):
    if not a.filter_bench:
        return None
    out = os.path.join(a.work, "filter_bench.json")
    run([a.filter_bench, "--benchmark_format=json", "--benchmark_out=" + out, "--benchmark_repetitions=3",
         "--benchmark_report_aggregates_only=true"])
    with open(out) as f:
        return [{"name": b["name"], "us": b["real_time"], "cpu_us": b["cpu_time"]} for b in json.load(f)["benchmarks"]
                if b.get("aggregate_name") == "median"]


# --- the page --------------------------------------------------------------------------------

def cell(f):
    if not f.get("frames"):
        return "–"
    return "%.2f / %.2f / %.2f m [%.0f %%]" % (f["median_m"], f["mean_m"], f["p90_m"], 100 * f["share"])


def targets_section(cont, kid, speed):
    """Which of issue 26's targets this page measures, and where."""
    half = sum(1 for r in cont if r["filtered"].get("median_m", 1e9) <= 0.5 * r["fused"].get("median_m", 0))
    full = sum(1 for r in cont if r["filtered"].get("share", 0) >= 0.999)
    ok = sum(1 for k in kid if k["recovery_frames"] is not None and k["recovery_frames"] <= 30)
    fps = min((r["localize_fps"] for r in cont if r["localize_fps"]), default=0)
    step = [s["us"] for s in (speed or []) if s["name"].startswith("BM_TemporalFilterStep/1000")]
    lines = ["", "## The issue's targets: what was measured here", "",
             "| target (issue 26) | measured here | result |", "|---|---|---|",
             "| sim18, 15,000-frame Table-1 mapping, stripes >= 1,000 frames: median <= 0.12 m, p90 <= 0.35 m, "
             "100 % of frames | **not measured** (the mapping run alone takes hours on this machine) | – |",
             "| small and big under another light (localize_temporal.md setting): filtered median <= half of "
             "fused | **not measured** in that setting; the same comparison on the `small` continuous runs "
             "above (same light) | filtered <= half of fused on %d of %d runs |" % (half, len(cont)),
             "| an estimate on 100 %% of frames | `small` continuous runs | %d of %d runs (the filter starts on "
             "the first frame with a landmark estimate) |" % (full, len(cont)),
             "| kidnapped: within 0.5 m within 30 frames, 10 of 10 seeds | `small`, %d concatenated cases | "
             "%d of %d |" % (len(kid), ok, len(kid)),
             "| <= 0.2 ms per frame at the default particle count | Google Benchmark below | %s |"
             % (("%.0f µs wall (shared machine; CPU time below)" % step[0]) if step else "not run"),
             "| `localize --filter` >= 40 frames/s on 2 cores | the continuous runs (wall time of the whole "
             "command, on the shared machine named above: not a speed figure while other jobs ran) | %s |" % (
                 "slowest run %.1f frames/s" % fps if fps else "not timed in this run (`--reuse`)"),
             "| odometry alone as a row | every continuous run | see the table |"]
    return lines


def commit():
    try:
        return subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True,
                              cwd=os.path.dirname(os.path.abspath(__file__))).stdout.strip()
    except OSError:
        return "?"


def summary_lines(cont):
    """Counts over the continuous runs, so that the page's reading follows its figures."""
    def med(r, k):
        return r[k].get("median_m", float("inf"))

    def mean(r, k):
        return r[k].get("mean_m", float("inf"))

    n = len(cont)
    return ["", "In short, over the %d continuous runs: filtered beats fused in median on %d, in mean on %d and "
            "in p90 on %d; odometry alone beats filtered in median on %d." % (
                n, sum(med(r, "filtered") < med(r, "fused") for r in cont),
                sum(mean(r, "filtered") < mean(r, "fused") for r in cont),
                sum(r["filtered"].get("p90_m", 1e9) < r["fused"].get("p90_m", 1e9) for r in cont),
                sum(med(r, "odometry") < med(r, "filtered") for r in cont)),
            "These runs are 500 frames (100 s, 20-30 m): too short for the simulator's odometry to drift far,",
            "while the landmark estimates can be wrong together for stretches of frames (on the demo's test run",
            "all three were 5-7 m off for 40 frames). The filter takes each frame's estimates as independent",
            "and, where such a stretch holds views like the mapping views, follows it: sensor resetting waits",
            "for three frames of supported, consistent disagreement, which a stretch of that kind provides."]


def write_page(a, cont, kid, speed, measured_commit=None):
    lines = ["# The temporal filter (issue 26)", "",
             "The `filtered` estimator (localize/temporal_filter.h: a particle filter over (x, y, yaw) with the",
             "wheel odometry as its motion model, the landmark estimates as robust measurements, the binary",
             "prior's codes and sensor resetting) beside today's `fused` estimate and odometry alone, on the",
             "same test frames.", "",
             "- Date: %s" % datetime.date.today().isoformat(),
             "- Machine: AMD EPYC, 2 cores, Debian 12 (shared with other jobs while it ran)",
             "- Commit: %s" % (measured_commit or commit()),
             "- Reproduce (after `SLOWMARK_BUILD_BENCH=ON ./setup.sh`):", "", "```sh",
             "python3 bench/localize_filter.py --slowmark build/bin/slowmark --work out/filter \\",
             "    --filter-bench build/bin/localize_filter_bench --out docs/results", "```", "",
             "Model: `slowmark demo --seed %d` on the `small` garden (1500-frame random mapping run with the"
             % a.model_seed,
             "boards, three landmarks, landmark-SFA with the binary-code prior). Test runs: `small`, boards off,",
             "%d frames each, simulator seeds %s. These seeds were not used while the filter's defaults were"
             % (a.frames, ", ".join(map(str, a.seeds))),
             "chosen: those come from the synthetic cases of tests/localize/temporal_filter_test.cpp and from",
             "the demo's own 400-frame stripes test run (simulator seed %d), and since the expected-error sigma "
             "from the runs of simulator seeds 201 and 202 (`--seeds 201 202`)." % (a.model_seed + 1000), "",
             "## Continuous test runs", "",
             "Each cell: median / mean / p90 error [share of the test frames with an estimate]. "
             "\"Odometry alone\" is the odometry integrated from the true first pose, which no robot is given "
             "and the filter is not: it shows how far the odometry drifts, not a method a mower could run.", "",
             "| run | drift | filtered, all frames | filtered, frames with fused | fused | odometry alone | localize --filter |",
             "|---|---|---|---|---|---|---|"]
    for r in cont:
        lines.append("| %s seed %d | %dx | %s | %s | %s | %s | %s |" % (
            r["trajectory"], r["seed"], r["drift"], cell(r["filtered"]), cell(r["filtered_on_fused_frames"]),
            cell(r["fused"]), cell(r["odometry"]),
            "%.1f frames/s" % r["localize_fps"] if r["localize_fps"] else "not timed (--reuse)"))
    lines += summary_lines(cont)
    lines += targets_section(cont, kid, speed)
    ok = [k for k in kid if k["recovery_frames"] is not None and k["recovery_frames"] <= 30]
    lines += ["", "## Kidnapped robot", "",
              "Frames after the jump until the filtered estimate is within 0.5 m of the truth and stays there",
              "for 10 frames (target: <= 30 in every case). **%d of %d cases met it.**" % (len(ok), len(kid)), "",
              "| case | first part | second part | jump | turn | filter seed | error before the jump (median of 10 frames) | frames to recover |",
              "|---|---|---|---|---|---|---|---|"]
    for k in kid:
        rec = "never" if k["recovery_frames"] is None else str(k["recovery_frames"])
        lines.append("| %d | %s [0, %d) | %s from %d | %.1f m | %.2f rad | %d | %.2f m | %s |" % (
            k["case"], k["a"], k["cut_a"], k["b"], k["cut_b"], k["jump_m"], k["turn_rad"], k["filter_seed"],
            k["error_before_jump_m"], rec))
    if speed:
        lines += ["", "## Speed", "", "Google Benchmark `localize_filter_bench` (median of 3 repetitions), one `Step`:",
                  "odometry increment plus three landmark estimates per frame.", "",
                  "| benchmark | wall time per frame | CPU time per frame |", "|---|---|---|"]
        for s in speed:
            lines.append("| `%s` | %.1f µs | %.1f µs |" % (s["name"].replace("_median", ""), s["us"], s["cpu_us"]))
    os.makedirs(a.out, exist_ok=True)
    with open(os.path.join(a.out, "localize_filter.json"), "w") as f:
        json.dump({"commit": measured_commit or commit(), "continuous": cont, "kidnap": kid, "speed": speed,
                   "commands": LOG}, f, indent=2)
    with open(os.path.join(a.out, "localize_filter.md"), "w") as f:
        f.write("\n".join(lines) + "\n")


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--slowmark", default="build/bin/slowmark")
    p.add_argument("--filter-bench", default="", help="localize_filter_bench executable (speed rows)")
    p.add_argument("--work", default="out/filter")
    p.add_argument("--out", default="docs/results")
    p.add_argument("--model-seed", type=int, default=1)
    p.add_argument("--seeds", type=int, nargs="+", default=[101, 102])
    p.add_argument("--frames", type=int, default=500)
    p.add_argument("--kidnaps", type=int, default=10)
    p.add_argument("--page-only", action="store_true",
                   help="rewrite the page from --out/localize_filter.json without running anything")
    p.add_argument("--reuse", action="store_true",
                   help="keep estimates already in --work (after a model change, leave it off)")
    a = p.parse_args()
    if a.filter_bench and not os.path.exists(a.filter_bench):
        sys.exit("--filter-bench %s: no such file (SLOWMARK_BUILD_BENCH=ON ./setup.sh builds it)" % a.filter_bench)
    if a.page_only:
        with open(os.path.join(a.out, "localize_filter.json")) as f:
            j = json.load(f)
        LOG.extend(j["commands"])
        write_page(a, j["continuous"], j["kidnap"], j["speed"], j.get("commit"))
        return
    os.makedirs(a.work, exist_ok=True)
    model = os.path.join(build_model(a), "model")
    cont = continuous(a, model)
    kid = kidnaps(a, model)
    speed = filter_speed(a)
    write_page(a, cont, kid, speed)
    print("wrote", os.path.join(a.out, "localize_filter.md"))


if __name__ == "__main__":
    main()
