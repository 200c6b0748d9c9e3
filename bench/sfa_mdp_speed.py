#!/usr/bin/env python3
"""The default slowmark 4-layer SFA network in MDP (python3-mdp), for the speed comparison.

Reads what `sfa_bench --export=DIR` wrote (the same views, and slowmark's features and timings
on them), builds the same network from MDP's hinet parts, trains it on the training views,
executes it on the test views, and compares: time, peak memory, and per-component correlation
of the slow features with slowmark's (plus the top layer's Δ-values). Writes DIR/mdp_timing.json
and, with --json, a combined result file.

  build/bin/sfa_bench --export=/tmp/sfa_export
  /usr/bin/python3 bench/sfa_mdp_speed.py /tmp/sfa_export --json docs/results/sfa_speed.json

Network (slowmark's DefaultLayers() in sfa/hierarchy.cpp, training noise off in both):
  layer  switchboard (in grid, field, spacing, channel dim)   node
  1      120x120, 10, 5, 1   -> 23x23    SFA 16 -> quadratic -> SFA 16 -> cutoff +-4
  2      23x23,   5,  2, 16  -> 10x10    SFA 24 -> quadratic -> SFA 24 -> cutoff +-4
  3      10x10,   4,  2, 24  -> 4x4      SFA 32 -> quadratic -> SFA 32 -> cutoff +-4
  4      4x4,     4,  1, 32  -> 1        SFA 32 -> quadratic -> SFA 16 -> cutoff +-4
Every layer is a CloneLayer (shared weights), as in slowmark. The SFA nodes use MDP's default
rank_deficit_method='none': with 'auto'/'pca'/'svd', MDP 3.6's _find_blank_data_idx() flags a
column as blank when it is zero in the rows that are zero in the first row - which happens for
the exactly decorrelated outputs of the reduction SFA - and silently drops the slowest input
(see docs/sfa.md). MDP trains from chunks of views;
a derivative across a chunk boundary is lost there (chunk-1 of ~5000), slowmark keeps it.
"""
import argparse
import json
import os
import resource
import sys
import time

import numpy as np

LAYERS = [  # field, spacing, reduce, out
    (10, 5, 16, 16),
    (5, 2, 24, 24),
    (4, 2, 32, 32),
    (4, 1, 32, 16),
]
CLIP = 4.0


def build_network(size):
    import mdp
    nodes = []
    grid, channels = size, 1
    for field, spacing, reduce_dim, out_dim in LAYERS:
        board = mdp.hinet.Rectangular2dSwitchboard(
            in_channels_xy=(grid, grid), field_channels_xy=(field, field),
            field_spacing_xy=(spacing, spacing), in_channel_dim=channels)
        flow = mdp.Flow([
            mdp.nodes.SFANode(input_dim=board.out_channel_dim, output_dim=reduce_dim),
            mdp.nodes.QuadraticExpansionNode(),
            mdp.nodes.SFANode(output_dim=out_dim),
            mdp.nodes.CutoffNode(-CLIP, CLIP),
        ])
        layer = mdp.hinet.CloneLayer(mdp.hinet.FlowNode(flow), n_nodes=board.output_channels)
        nodes += [board, layer]
        grid, channels = board.out_channels_xy[0], out_dim
    return mdp.Flow(nodes)


class Chunks:
    """Re-iterable float64 chunks of views in [0, 1] (MDP replays them for every phase)."""

    def __init__(self, views, chunk):
        self.views, self.chunk = views, chunk

    def __iter__(self):
        for start in range(0, len(self.views), self.chunk):
            yield self.views[start:start + self.chunk].reshape(-1, self.views.shape[1] * self.views.shape[2]) / 255.0


def load_views(path, size):
    raw = np.fromfile(path, dtype=np.uint8)
    return raw.reshape(-1, size, size)


def compare_layers(flow, test, directory):
    """Median over channels of |corr| between MDP's and slowmark's outputs of every layer."""
    x = test[:50].reshape(min(50, len(test)), -1) / 255.0
    medians = []
    for layer in range(len(flow) // 2):
        ours_path = os.path.join(directory, "slowmark_layer%d.f64" % (layer + 1))
        if not os.path.exists(ours_path):
            break
        theirs = flow[:2 * layer + 2].execute(x)
        ours = np.fromfile(ours_path).reshape(theirs.shape)
        channels = flow[2 * layer + 1].node.output_dim
        a = theirs.reshape(len(x), -1, channels).reshape(-1, channels)
        b = ours.reshape(len(x), -1, channels).reshape(-1, channels)
        corr = [abs(np.corrcoef(a[:, j], b[:, j])[0, 1]) for j in range(channels)]
        medians.append(float(np.median(corr)))
    return medians


def peak_rss_mb():
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("dir", help="folder written by sfa_bench --export")
    parser.add_argument("--size", type=int, default=120)
    parser.add_argument("--chunk", type=int, default=250, help="views per MDP training chunk")
    parser.add_argument("--json", help="write the combined slowmark/MDP result here")
    args = parser.parse_args()

    train = load_views(os.path.join(args.dir, "views_train.u8"), args.size)
    test = load_views(os.path.join(args.dir, "views_test.u8"), args.size)
    ours = json.load(open(os.path.join(args.dir, "slowmark_timing.json")))
    ours_features = np.fromfile(os.path.join(args.dir, "slowmark_test_features.f64")).reshape(len(test), -1)

    flow = build_network(args.size)
    c0, t0 = time.process_time(), time.time()
    flow.train([None if i % 2 == 0 else Chunks(train, args.chunk) for i in range(len(flow))])
    c1, t1 = time.process_time(), time.time()
    features = np.vstack([flow.execute(c) for c in Chunks(test, args.chunk)])
    c2, t2 = time.process_time(), time.time()

    layer_corr = compare_layers(flow, test, args.dir)
    top_sfa = flow[-1].node._flow[2]
    corr = [abs(float(np.corrcoef(features[:, j], ours_features[:, j])[0, 1])) for j in range(features.shape[1])]
    mdp_delta = [float(d) for d in top_sfa.d]
    our_delta = ours["layer_deltas"][-1]
    result = {
        "train_views": int(len(train)), "test_views": int(len(test)),
        "mdp": {"train_seconds": t1 - t0, "execute_seconds": t2 - t1,
                "train_cpu_seconds": c1 - c0, "execute_cpu_seconds": c2 - c1,
                "execute_views_per_second": len(test) / (t2 - t1), "peak_rss_mb": peak_rss_mb(),
                "top_layer_delta": mdp_delta, "chunk_views": args.chunk},
        "slowmark": ours,
        "speedup_train": (t1 - t0) / ours["train_seconds"],
        "speedup_execute": (t2 - t1) / ours["execute_seconds"],
        "cpu_ratio_train": (c1 - c0) / ours["train_cpu_seconds"],
        "cpu_ratio_execute": (c2 - c1) / ours["execute_cpu_seconds"],
        "load_average": os.getloadavg(),
        "abs_correlation_per_component": corr,
        "layer_median_abs_correlation_first_views": layer_corr,
        "top_layer_delta_relative_difference": [abs(a - b) / b for a, b in zip(our_delta, mdp_delta)],
    }
    json.dump(result["mdp"], open(os.path.join(args.dir, "mdp_timing.json"), "w"), indent=2)
    if args.json:
        with open(args.json, "w") as f:
            json.dump(result, f, indent=2)
            f.write("\n")
    print("MDP: train %.1f s, execute %.2f s (%.0f views/s), peak %.0f MB" % (
        t1 - t0, t2 - t1, len(test) / (t2 - t1), peak_rss_mb()))
    print("slowmark: train %.1f s, execute %.2f s (%.0f views/s), peak %.0f MB" % (
        ours["train_seconds"], ours["execute_seconds"], ours["execute_views_per_second"], ours["peak_rss_mb"]))
    print("speed-up (wall): train %.1fx, execute %.1fx; CPU-time ratio: train %.1fx, execute %.1fx" % (
        result["speedup_train"], result["speedup_execute"], result["cpu_ratio_train"], result["cpu_ratio_execute"]))
    print("|corr| per component:", " ".join("%.4f" % c for c in corr))
    print("per-layer median |corr| of channels (first test views):", " ".join("%.4f" % c for c in layer_corr))
    print("top-layer delta rel. diff:", " ".join("%.4f" % d for d in result["top_layer_delta_relative_difference"]))
    return 0


if __name__ == "__main__":
    sys.exit(main())
