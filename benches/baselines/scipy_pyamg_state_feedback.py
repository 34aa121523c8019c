#!/usr/bin/env python3
"""SciPy baseline of the sparse state-feedback design: a SciPy user's best route (issue 17).

For an undirected scenario written by `obsblock generate` (actuators and compromised nodes in
the file, blocking at the compromised nodes), what a careful SciPy user would do without
obsblock:

1. the eigenpair (lambda_p, v_p) of the `mode`-th smallest eigenvalue of L by LOBPCG,
   preconditioned by pyamg's smoothed aggregation (the standard algebraic multigrid for graph
   Laplacians), with the consensus vector (mode 1) as a constraint;
2. the q - 1 null-space solves (L - lambda_p I) x_j = -B u_j, v_p^T x_j = 0 by MINRES on the
   symmetric indefinite bordered system [[L - lambda_p I, v_p], [v_p^T, 0]];
3. N1 = [v_p, x_1 .. x_{q-1}], N2 = [0, u_1 .. u_{q-1}], h in null(N4) (N4 = rows of N1 at the
   compromised nodes), vhat = N1 h, g = N2 h, and the low-rank F2 = g v_p^T / (v_p^T vhat).

Prints one JSON object: lambda_p, the seconds of each stage and in all, LOBPCG iterations, the
eigen-residual ||L v - lambda v|| / ||L||_1, the null-space residual
||(L - lambda I) vhat + B g|| / (||L||_1 ||vhat||), max |vhat| at the compromised nodes and
||F2||_F, to compare with `obsblock design SCENARIO --approach state --json` on the same file in
the same sitting.

Not part of the test suite (obsblock never depends on Python); run it by hand with numpy, scipy
and pyamg installed:
    python3 benches/baselines/scipy_pyamg_state_feedback.py SCENARIO.json [--mode INDEX]
"""

import json
import sys
import time

import numpy as np
import pyamg
import scipy.sparse as sp
import scipy.sparse.linalg as spla


def load(path):
    with open(path) as f:
        scenario = json.load(f)
    net = scenario["network"]
    if net.get("directed", False):
        sys.exit("this baseline is for undirected networks (LOBPCG needs a symmetric L)")
    n = net["nodes"]
    edges = np.array([[e[0] - 1, e[1] - 1] for e in net["edges"]])
    weights = np.array([e[2] if len(e) > 2 else 1.0 for e in net["edges"]])
    adjacency = sp.coo_matrix((weights, (edges[:, 0], edges[:, 1])), shape=(n, n))
    adjacency = (adjacency + adjacency.T).tocsr()
    lap = sp.diags(np.asarray(adjacency.sum(axis=1)).ravel()) - adjacency
    actuators = np.array(scenario["actuators"]) - 1
    compromised = np.array(scenario["compromised"]) - 1
    return lap.tocsr(), actuators, compromised


def eigenpair(lap, mode, rng):
    """The mode-th smallest eigenpair (1-based, mode >= 2) by preconditioned LOBPCG."""
    n = lap.shape[0]
    ml = pyamg.smoothed_aggregation_solver(lap + 1e-8 * sp.identity(n, format="csr"))
    precond = ml.aspreconditioner()
    ones = np.ones((n, 1)) / np.sqrt(n)
    block = mode - 1
    start = rng.standard_normal((n, block + 2))
    values, vectors, history = spla.lobpcg(
        lap, start, M=precond, Y=ones, largest=False, tol=1e-10, maxiter=2000,
        retResidualNormsHistory=True,
    )
    order = np.argsort(values)
    k = order[block - 1]
    return values[k], vectors[:, k], len(history)


def null_space_solves(lap, lam, v, actuators):
    """x_j with (L - lambda I) x_j + v mu = -B u_j, v^T x = 0, for a basis u_j of {u : v_B^T u = 0}."""
    n = lap.shape[0]
    q = len(actuators)
    vb = v[actuators]
    # Orthonormal basis of the complement of v_B in R^q.
    basis = np.linalg.svd(vb.reshape(1, q))[2][1:].T
    bordered = sp.bmat([[lap - lam * sp.identity(n), v.reshape(n, 1)], [v.reshape(1, n), None]])
    bordered = bordered.tocsr()
    xs = []
    for j in range(basis.shape[1]):
        rhs = np.zeros(n + 1)
        rhs[actuators] = -basis[:, j]
        x, info = spla.minres(bordered, rhs, rtol=1e-12, maxiter=20000)
        if info != 0:
            sys.exit(f"MINRES did not converge (info {info})")
        xs.append(x[:n])
    return np.column_stack(xs), basis


def main():
    args = sys.argv[1:]
    if not args:
        sys.exit(__doc__)
    mode = int(args[args.index("--mode") + 1]) if "--mode" in args else 2
    rng = np.random.default_rng(7)
    start = time.perf_counter()
    lap, actuators, compromised = load(args[0])
    loaded = time.perf_counter()
    lam, v, iterations = eigenpair(lap, mode, rng)
    eig_done = time.perf_counter()
    xs, basis = null_space_solves(lap, lam, v, actuators)
    solved = time.perf_counter()
    n, q = lap.shape[0], len(actuators)
    n1 = np.column_stack([v, xs])
    n2 = np.column_stack([np.zeros(q), basis])
    h = np.linalg.svd(n1[compromised])[2][-1]
    vhat, g = n1 @ h, n2 @ h
    scale = vhat[np.argmax(np.abs(vhat))]
    vhat, g = vhat / scale, g / scale
    vhat_norm = np.linalg.norm(vhat)
    vhat, g = vhat / vhat_norm, g / vhat_norm
    f2_norm = np.linalg.norm(g) * np.linalg.norm(v) / abs(v @ vhat)
    done = time.perf_counter()
    norm1 = abs(lap).sum(axis=0).max()
    residual = lap @ vhat - lam * vhat
    residual[actuators] += g
    print(json.dumps({
        "nodes": n,
        "lambda_p": lam,
        "seconds": {"load": loaded - start, "eigenpair": eig_done - loaded,
                    "null_space": solved - eig_done, "total": done - start},
        "lobpcg_iterations": iterations,
        "eigen_residual": float(np.linalg.norm(lap @ v - lam * v) / norm1),
        "null_space_residual": float(np.linalg.norm(residual) / norm1),
        "vhat_at_compromised": float(np.abs(vhat[compromised]).max()),
        "f2_frobenius": float(f2_norm),
    }, indent=1))


if __name__ == "__main__":
    main()
