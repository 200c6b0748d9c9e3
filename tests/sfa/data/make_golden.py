#!/usr/bin/env python3
"""Reference SFA results from MDP (python3-mdp), for tests/sfa/mdp_agreement_test.cpp.

Two modes:
  make_golden.py --write-golden DIR
      Generates the golden inputs (fixed seed) and writes, for linear SFA ("linear") and an
      SFA2 node ("sfa2"), DIR/mdp_<kind>_input.csv, DIR/mdp_<kind>_output.csv and
      DIR/mdp_<kind>_delta.csv. Run from the repository root:
        /usr/bin/python3 tests/sfa/data/make_golden.py --write-golden tests/sfa/data
  make_golden.py --fit INPUT.csv --degree 1|2 --output-dim K --out-prefix PREFIX
      Trains MDP's SFANode (degree 1) or SFA2Node (degree 2) on INPUT.csv (header; optional
      'sequence' column separating sequences, each trained as its own chunk so no derivative
      crosses a gap) and writes PREFIX_output.csv and PREFIX_delta.csv.

MDP semantics used (mdp.nodes.SFANode): C = centred covariance / (T-1), dC = derivative
second moments / (Td-1), derivative x[t+1]-x[t] within a chunk, Δ ascending.
"""
import argparse
import csv
import sys

import numpy as np


def read_input(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], [r for r in rows[1:] if r]
    data = np.array([[float(v) for v in r] for r in body])
    if "sequence" in header:
        col = header.index("sequence")
        seq = data[:, col]
        data = np.delete(data, col, axis=1)
        chunks, start = [], 0
        for i in range(1, len(seq) + 1):
            if i == len(seq) or seq[i] != seq[i - 1]:
                chunks.append(data[start:i])
                start = i
        return chunks
    return [data]


def fit(chunks, degree, output_dim):
    import mdp
    if degree == 1:
        node = mdp.nodes.SFANode(output_dim=output_dim)
    else:
        node = mdp.nodes.SFA2Node(output_dim=output_dim)
    for chunk in chunks:
        node.train(chunk)
    node.stop_training()
    return node.d, node.execute(np.vstack(chunks))


def write_matrix(path, header, matrix):
    with open(path, "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(header)
        for row in np.atleast_2d(matrix):
            w.writerow([repr(float(v)) for v in row])


def write_results(prefix, delta, output):
    write_matrix(prefix + "_delta.csv", ["delta"], np.asarray(delta).reshape(-1, 1))
    write_matrix(prefix + "_output.csv", ["y%d" % (j + 1) for j in range(output.shape[1])], output)


def golden_chunks(rng, lengths, dim, slow_dim):
    """Random mixtures of slow and fast sines plus noise, one chunk per sequence."""
    mixing = rng.normal(size=(slow_dim + 2, dim))
    chunks = []
    for n in lengths:
        t = np.arange(n) / n * 2 * np.pi
        phase = rng.uniform(0, 2 * np.pi, size=slow_dim + 2)
        freq = np.concatenate([np.arange(1, slow_dim + 1), [23.0, 37.0]])
        sources = np.sin(np.outer(t, freq) + phase)
        chunks.append(sources @ mixing + 0.05 * rng.normal(size=(n, dim)))
    return chunks


def golden_sfa2_chunks(rng, lengths):
    """Wiskott-style nonlinear mixtures: slow s(t) hidden in quadratic terms of fast signals."""
    chunks = []
    for n in lengths:
        t = np.linspace(0, 2 * np.pi, n)
        p = rng.uniform(0, 2 * np.pi)
        x1 = np.sin(t + p) + np.cos(11 * t) ** 2
        x2 = np.cos(11 * t)
        x3 = np.sin(2 * t + p) + np.sin(17 * t) * np.cos(11 * t)
        x4 = np.sin(17 * t)
        chunks.append(np.column_stack([x1, x2, x3, x4]) + 0.01 * rng.normal(size=(n, 4)))
    return chunks


def write_golden(directory):
    rng = np.random.default_rng(20240601)
    cases = {
        "linear": (golden_chunks(rng, [300, 200, 250], dim=6, slow_dim=3), 1, 4),
        "sfa2": (golden_sfa2_chunks(rng, [400, 300]), 2, 4),
    }
    for kind, (chunks, degree, output_dim) in cases.items():
        header = ["sequence"] + ["x%d" % (j + 1) for j in range(chunks[0].shape[1])]
        body = np.vstack([np.column_stack([np.full(len(c), i), c]) for i, c in enumerate(chunks)])
        with open("%s/mdp_%s_input.csv" % (directory, kind), "w", newline="") as f:
            w = csv.writer(f, lineterminator="\n")
            w.writerow(header)
            for row in body:
                w.writerow([str(int(row[0]))] + [repr(float(v)) for v in row[1:]])
        delta, output = fit(chunks, degree, output_dim)
        write_results("%s/mdp_%s" % (directory, kind), delta, output)
        print("%s: %d samples, delta %s" % (kind, body.shape[0], np.array2string(delta, precision=6)))


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--write-golden", metavar="DIR")
    parser.add_argument("--fit", metavar="INPUT")
    parser.add_argument("--degree", type=int, default=1)
    parser.add_argument("--output-dim", type=int, default=2)
    parser.add_argument("--out-prefix")
    args = parser.parse_args()
    if args.write_golden:
        write_golden(args.write_golden)
    elif args.fit and args.out_prefix:
        delta, output = fit(read_input(args.fit), args.degree, args.output_dim)
        write_results(args.out_prefix, delta, output)
    else:
        parser.error("give --write-golden DIR or --fit INPUT --out-prefix PREFIX")
    return 0


if __name__ == "__main__":
    sys.exit(main())
