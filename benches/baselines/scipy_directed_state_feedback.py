#!/usr/bin/env python3
"""SciPy baseline of the directed state-feedback design by products alone (issue 17).

For a directed scenario written by `obsblock generate --directed` (actuators and compromised
nodes in the file, blocking at the compromised nodes), what a careful SciPy user would do
without obsblock once a sparse LU fills in (random directed networks):

1. the right and left eigenpairs of the `mode`-th eigenvalue from the low end (0-based, 1 is
   the slowest nontrivial one) by ARPACK on L and on L^T (`eigs(which='SR')`, products only),
   with as many modes as obsblock computes (`mode + 2`) and its basis size;
2. the q - 1 null-space solves (L - lambda I) x_j + w mu = -B u_j, v^T x_j = 0 (u_j spanning
   {u : w^T B u = 0}) by restarted GMRES(50) on the bordered matrix, with the Jacobi
   preconditioner diag(L) - lambda (1 on the border), as obsblock does;
3. N1 = [v, x_1 .. x_{q-1}], N2 = [0, u_1 .. u_{q-1}], h in null(N4) (N4 = rows of N1 at the
   compromised nodes), vhat = N1 h, g = N2 h, F2 = g w^T / (w^T vhat).

A real lambda_p only (the scenarios of BENCHMARKS.md); no Newton refinement of the eigenpair.
Prints one JSON object: lambda_p, the seconds of each stage and in all, the products, the
eigen-residuals relative to ||L||_1, the null-space residual and max |vhat| at the compromised
nodes, to compare with `obsblock design SCENARIO --approach state --json` in the same sitting.

Not part of the test suite (obsblock never depends on Python); run it by hand with numpy and
scipy installed:
    python3 benches/baselines/scipy_directed_state_feedback.py SCENARIO.json [--mode INDEX]
"""

import json
import sys
import time

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla


def load(path):
    with open(path) as f:
        scenario = json.load(f)
    net = scenario["network"]
    n = net["nodes"]
    edges = np.array([[e[0] - 1, e[1] - 1] for e in net["edges"]])
    weights = np.array([e[2] if len(e) > 2 else 1.0 for e in net["edges"]])
    # Edge i -> k: node k listens to node i, L[k, i] = -w.
    a = sp.coo_matrix((weights, (edges[:, 1], edges[:, 0])), shape=(n, n)).tocsr()
    lap = (sp.diags(np.asarray(a.sum(axis=1)).ravel()) - a).tocsr()
    actuators = np.array(scenario["actuators"]) - 1
    compromised = np.array(scenario["compromised"]) - 1
    return lap, actuators, compromised


def counted(matrix):
    count = [0]

    def matvec(x):
        count[0] += 1
        return matrix @ x

    return spla.LinearOperator(matrix.shape, matvec=matvec, dtype=float), count


def slowest(matrix, k, ncv, mode):
    op, count = counted(matrix)
    values, vectors = spla.eigs(op, k=k, which="SR", tol=1e-12, ncv=ncv, maxiter=100_000)
    order = np.argsort(values.real)
    value, vector = values[order[mode]], vectors[:, order[mode]]
    phase = vector[np.argmax(np.abs(vector))]
    vector = (vector * np.conj(phase) / abs(phase)).real
    return value.real, vector / np.linalg.norm(vector), count[0]


def main():
    path = sys.argv[1]
    mode = int(sys.argv[sys.argv.index("--mode") + 1]) if "--mode" in sys.argv else 1
    lap, actuators, compromised = load(path)
    n = lap.shape[0]
    scale = abs(lap).sum(axis=0).max()
    k = mode + 2
    ncv = max(3 * (k + 1), k + 1 + 40)
    t0 = time.perf_counter()
    lam, v, right_products = slowest(lap, k, ncv, mode)
    lam_left, w, left_products = slowest(lap.T.tocsr(), k, ncv, mode)
    t1 = time.perf_counter()
    q = len(actuators)
    c = w[actuators]
    u = np.linalg.svd(c.reshape(1, -1))[2][1:].T  # q x (q - 1), c^T u = 0
    kkt = sp.bmat([[lap - lam * sp.identity(n), sp.csr_matrix(w.reshape(-1, 1))],
                   [sp.csr_matrix(v.reshape(1, -1)), None]]).tocsr()
    diagonal = np.concatenate([lap.diagonal() - lam, [1.0]])
    jacobi = sp.diags(1.0 / diagonal)
    iterations = [0]

    def step(_):
        iterations[0] += 1

    xs = []
    for j in range(q - 1):
        b = np.zeros(n + 1)
        b[actuators] = -u[:, j]
        x, info = spla.gmres(kkt, b, rtol=1e-12, restart=50, maxiter=20_000, M=jacobi,
                             callback=step, callback_type="pr_norm")
        if info != 0:
            raise SystemExit(f"GMRES did not converge (info {info})")
        xs.append(x[:n])
    t2 = time.perf_counter()
    n1 = np.column_stack([v] + xs)
    n2 = np.column_stack([np.zeros(q)] + [u[:, j] for j in range(q - 1)])
    n4 = n1[compromised, :]
    h = np.linalg.svd(n4)[2][-1]
    vhat, g = n1 @ h, n2 @ h
    g, vhat = g / np.linalg.norm(vhat), vhat / np.linalg.norm(vhat)
    f2_norm = np.linalg.norm(g) * np.linalg.norm(w) / abs(w @ vhat)
    t3 = time.perf_counter()
    residual = lap @ vhat - lam * vhat
    residual[actuators] += g
    print(json.dumps({
        "nodes": n,
        "lambda_p": lam,
        "left_lambda_p": lam_left,
        "seconds": {"eigs_right_and_left": round(t1 - t0, 3), "gmres": round(t2 - t1, 3),
                    "rest": round(t3 - t2, 3), "total": round(t3 - t0, 3)},
        "products": {"right": right_products, "left": left_products,
                     "gmres_iterations": iterations[0]},
        "eigen_residual": np.linalg.norm(lap @ v - lam * v) / scale,
        "left_residual": np.linalg.norm(lap.T @ w - lam * w) / scale,
        "null_space_residual": np.linalg.norm(residual) / scale,
        "blocking_residual": float(np.abs(vhat[compromised]).max()),
        "f2_norm": f2_norm,
    }))


if __name__ == "__main__":
    main()
