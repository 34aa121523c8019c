#!/usr/bin/env python3
"""Dense NumPy baseline of the state-feedback design by the full formula, for timing comparisons.

What a textbook implementation does, for an undirected scenario written by `obsblock generate`:
one full symmetric eigendecomposition of L, the null space of S = [L - lambda_p I, B] by a full
SVD, vhat (zero at the compromised nodes) from the null-space coefficients, and
B F2 = V' Lambda V'^{-1} - L with V' = V with v_p replaced by vhat. Prints a JSON object
{"F2": [[...]], "v_hat": [...], "lambda_p": x} like `obsblock design --json`.

Not part of the test suite (obsblock never depends on Python); run it by hand:
    python3 benches/baselines/numpy_full_formula.py SCENARIO.json [--mode INDEX]
    /usr/bin/time -v python3 ... (process start to JSON, as the issue measures)
"""

import json
import sys

import numpy as np


def laplacian(scenario):
    net = scenario["network"]
    n = net["nodes"]
    lap = np.zeros((n, n))
    for edge in net["edges"]:
        i, k = edge[0] - 1, edge[1] - 1
        w = edge[2] if len(edge) > 2 else 1.0
        lap[k, i] -= w
        lap[i, k] -= w
    lap[np.diag_indices(n)] = -lap.sum(axis=1)
    return lap


def main():
    path = sys.argv[1]
    mode = int(sys.argv[sys.argv.index("--mode") + 1]) if "--mode" in sys.argv else 1
    with open(path) as f:
        scenario = json.load(f)
    if scenario["network"].get("directed", False):
        sys.exit("numpy_full_formula.py: undirected scenarios only")
    lap = laplacian(scenario)
    n = lap.shape[0]
    act = [a - 1 for a in scenario["actuators"]]
    comp = [c - 1 for c in scenario["compromised"]]
    q = len(act)
    values, vectors = np.linalg.eigh(lap)
    lam = values[mode]
    b = np.zeros((n, q))
    b[act, range(q)] = 1.0
    s = np.hstack([lap - lam * np.eye(n), b])
    _, _, vt = np.linalg.svd(s)
    null = vt[n:].T  # (n + q) x q
    n1 = null[:n]
    n4 = n1[comp]
    _, _, ht = np.linalg.svd(n4)
    h = ht[-1]
    vhat = n1 @ h
    vhat /= np.linalg.norm(vhat)
    v_new = vectors.copy()
    v_new[:, mode] = vhat
    bf2 = v_new @ np.diag(values) @ np.linalg.inv(v_new) - lap
    f2 = bf2[act]
    print(json.dumps({"lambda_p": lam, "F2": f2.tolist(), "v_hat": vhat.tolist()}))


if __name__ == "__main__":
    main()
