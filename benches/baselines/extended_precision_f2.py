#!/usr/bin/env python3
"""A reference state-feedback gain F2 in extended precision, to tell which of two designs is right.

When the sparse and dense paths disagree (both passing their own residual certificates), neither
can be the judge. This script recomputes the design with every step more accurate than float64:
  * lambda_p, v_p and w_p by Newton steps on the bordered eigenproblem, residuals in
    np.clongdouble (64-bit mantissa) and corrections by a float64 sparse LU;
  * the q - 1 particular solutions of the null-space step the same way (iterative refinement);
  * the small steps (null(N4), vhat closest to v_p, F2 = [g, conj g] M^{-1} [w, conj w]^T) in
    mpmath at 40 digits.
The result depends only on the scenario and the mode, not on any basis choice, and is accurate
to about 1e-19 times the problem's conditioning.

Not part of the test suite (needs scipy and mpmath); run it by hand on an `obsblock generate`
scenario and compare with `obsblock design --json --full` output:
    python3 benches/baselines/extended_precision_f2.py SCENARIO.json --mode-index 2 \
        --compare sparse.json --compare dense.json
The mode index is 1-based and orders the spectrum as obsblock does (ascending real part, then
descending imaginary part). Prints {"lambda_p": [re, im], "F2": [[...]]} unless --compare is
given, then one line per compared file: ||F2 - F2_ref||_F / ||F2_ref||_F.
"""

import argparse
import json
import sys

import mpmath as mp
import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
import scipy.sparse.linalg as spla

mp.mp.dps = 40
LD = np.clongdouble


def laplacian(scenario):
    net = scenario["network"]
    n = net["nodes"]
    directed = net.get("directed", False)
    rows, cols, vals = [], [], []
    for edge in net["edges"]:
        i, k = edge[0] - 1, edge[1] - 1
        w = edge[2] if len(edge) > 2 else 1.0
        for a, b in [(i, k)] if directed else [(i, k), (k, i)]:
            rows += [b, b]
            cols += [a, b]
            vals += [-w, w]
    return sp.csr_matrix((vals, (rows, cols)), shape=(n, n))


class ExtendedProduct:
    """y = A x with every product and sum in extended precision."""

    def __init__(self, a):
        coo = a.tocoo()
        self.rows, self.cols = coo.row, coo.col
        self.vals = coo.data.astype(np.longdouble)
        self.n = a.shape[0]

    def __call__(self, x):
        out = np.zeros(self.n, dtype=LD)
        np.add.at(out, self.rows, self.vals * x[self.cols])
        return out


def refine_eigenpair(a, lam, v, steps=5):
    """Newton on (A - lam I) v = 0 with the normalisation c^H v = 1 (c = the start vector)."""
    n = a.shape[0]
    product = ExtendedProduct(a)
    c = v.copy()
    v = v.astype(LD) / LD(np.vdot(c, v))
    lam = LD(lam)
    for _ in range(steps):
        r = product(v) - lam * v
        bordered = sp.bmat(
            [[a - complex(lam) * sp.eye(n), -v.astype(complex)[:, None]], [c.conj()[None, :], None]],
            format="csc",
        )
        d = spla.spsolve(bordered, np.concatenate([-r.astype(complex), [0]]))
        v = v + d[:n].astype(LD)
        lam = lam + LD(d[n])
    return lam, v


def refine_solve(a, lam, rhs, v, border, steps=5):
    """x with (A - lam I) x + border mu = rhs, v^H x = 0, by iterative refinement."""
    n = a.shape[0]
    product = ExtendedProduct(a)
    lu = spla.splu(
        sp.bmat(
            [[a - complex(lam) * sp.eye(n), border.astype(complex)[:, None]],
             [v.astype(complex).conj()[None, :], None]],
            format="csc",
        )
    )
    x = np.zeros(n, dtype=LD)
    mu = LD(0)
    for _ in range(steps):
        r = rhs - (product(x) - lam * x + border * mu)
        d = lu.solve(np.concatenate([r.astype(complex), [complex(-np.sum(v.conj() * x))]]))
        x = x + d[:n].astype(LD)
        mu = mu + LD(d[n])
    return x


def to_mp(x):
    """Extended-precision entries as mpmath numbers (hi + lo float64 parts)."""
    hi = x.astype(complex)
    lo = (x - hi.astype(LD)).astype(complex)
    return [mp.mpc(h.real, h.imag) + mp.mpc(l.real, l.imag) for h, l in zip(hi, lo)]


def to_extended(z):
    hi = complex(z)
    lo = complex(z - mp.mpc(hi.real, hi.imag))
    return LD(hi) + LD(lo)


def dot(a, b):
    return mp.fsum(x * y for x, y in zip(a, b))


def reference_f2(scenario, mode_index):
    a = laplacian(scenario)
    n = a.shape[0]
    act = [x - 1 for x in scenario["actuators"]]
    comp = [x - 1 for x in scenario["compromised"]]
    q = len(act)
    values, left, right = sla.eig(a.toarray(), left=True, right=True)
    order = sorted(range(n), key=lambda i: (round(values[i].real, 12), -values[i].imag))
    p = order[mode_index - 1]
    lam, v = refine_eigenpair(a, values[p], right[:, p])
    _, w = refine_eigenpair(a.T.tocsr(), values[p], left[:, p].conj())  # A^T w = lam w
    vm, wm = to_mp(v), to_mp(w)
    # Inputs u_j spanning {u : w^T B u = 0}, pivoting on the largest |(B^T w)_j|.
    c = [wm[r] for r in act]
    pivot = max(range(q), key=lambda j: abs(c[j]))
    inputs = []
    for j in range(q):
        if j != pivot:
            u = [mp.mpc(0)] * q
            u[j] = mp.mpc(1)
            u[pivot] = -c[j] / c[pivot]
            inputs.append(u)
    # N1 = [v, x_1..x_{q-1}], N2 = [0, u_1..u_{q-1}] with (A - lam I) x_j = -B u_j.
    n1 = [vm]
    for u in inputs:
        rhs = np.zeros(n, dtype=LD)
        for j, r in enumerate(act):
            rhs[r] -= to_extended(u[j])
        n1.append(to_mp(refine_solve(a, lam, rhs, v, w.conj())))
    n2 = [[mp.mpc(0)] * q] + inputs
    n4 = mp.matrix([[n1[j][k] for j in range(q)] for k in comp])
    _, _, vh = mp.svd_c(n4, full_matrices=True)
    null = [[mp.conj(vh[t, j]) for j in range(q)] for t in range(len(comp), q)]
    # vhat = the point of span(N1 null) closest to v_p (least squares; F2 ignores its scale).
    span = [[dot(n1_col_k, h) for n1_col_k in zip(*n1)] for h in null]
    gram = mp.matrix([[dot([mp.conj(x) for x in s], t) for t in span] for s in span])
    proj = mp.matrix([dot([mp.conj(x) for x in s], vm) for s in span])
    y = mp.lu_solve(gram, proj)
    h = [mp.fsum(null[t][j] * y[t] for t in range(len(null))) for j in range(q)]
    vhat = [mp.fsum(n1[j][k] * h[j] for j in range(q)) for k in range(n)]
    g = [mp.fsum(n2[j][i] * h[j] for j in range(q)) for i in range(q)]
    if complex(lam).imag == 0.0:
        d = dot(wm, vhat)
        f2 = [[mp.re(g[i] * wk / d) for wk in wm] for i in range(q)]
    else:
        # B F2 = [vhat, conj vhat] diag(lam, conj lam) M^{-1} W^T - L [..] M^{-1} W^T
        #      = B [g, conj g] M^{-1} W^T, with W = [w, conj w], M = W^T [vhat, conj vhat].
        wc = [mp.conj(z) for z in wm]
        vc = [mp.conj(z) for z in vhat]
        m_inv = mp.inverse(mp.matrix([[dot(wm, vhat), dot(wm, vc)], [dot(wc, vhat), dot(wc, vc)]]))
        f2 = []
        for gi in g:
            c0 = gi * m_inv[0, 0] + mp.conj(gi) * m_inv[1, 0]
            c1 = gi * m_inv[0, 1] + mp.conj(gi) * m_inv[1, 1]
            f2.append([mp.re(c0 * x + c1 * y_) for x, y_ in zip(wm, wc)])
    return complex(lam), np.array([[float(x) for x in row] for row in f2])


def gain_of(report):
    sf = report["state_feedback"]
    return np.array(sf["F2"] if "F2" in sf else sf["f2"])


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenario")
    parser.add_argument("--mode-index", type=int, default=2)
    parser.add_argument("--compare", action="append", default=[])
    args = parser.parse_args()
    with open(args.scenario) as f:
        scenario = json.load(f)
    lam, f2 = reference_f2(scenario, args.mode_index)
    if not args.compare:
        json.dump({"lambda_p": [lam.real, lam.imag], "F2": f2.tolist()}, sys.stdout)
        return
    for path in args.compare:
        with open(path) as f:
            other = gain_of(json.load(f))
        print(f"{path}: {np.linalg.norm(other - f2) / np.linalg.norm(f2):.2e}")


if __name__ == "__main__":
    main()
