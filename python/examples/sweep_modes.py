"""Sweep the blocked mode over a network, designs in parallel threads.

obsblock releases the GIL while it computes, so a thread pool runs designs on every core. For
each of the slowest modes of a 300-node Watts-Strogatz-like ring, design state feedback that
blocks it at the compromised nodes, and print the gain it costs; then time the same eight
designs sequentially and in a pool of two threads.

    python examples/sweep_modes.py [--designs 8] [--threads 2] [--nodes 300]
"""

from __future__ import annotations

import argparse
import concurrent.futures
import time

import numpy as np

import obsblock


def ring_network(n: int, seed: int = 7) -> obsblock.Scenario:
    """A ring with seeded random chords: connected, simple spectrum."""
    rng = np.random.default_rng(seed)
    ring = [[k, k % n + 1] for k in range(1, n + 1)]
    chords = {tuple(sorted(rng.choice(np.arange(1, n + 1), 2, replace=False))) for _ in range(n)}
    edges = np.array(ring + [list(c) for c in chords if abs(c[0] - c[1]) not in (1, n - 1)])
    return obsblock.Scenario.from_edges(n, edges, actuators=[1, 2, 3], sensors=[10, 20, 30],
                                        compromised=[n // 2, n // 2 + 1], name=f"ring-{n}")


def gain_of(scenario: obsblock.Scenario, mode: int, approach: str = "state") -> tuple:
    report = obsblock.design(scenario, approach=approach, engine="dense", mode_index=mode)
    state = report["state_feedback"]
    return mode, report["blocked_mode"]["lambda_p"].real, state["gain_norm"]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--designs", type=int, default=8)
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--nodes", type=int, default=300)
    parser.add_argument("--approach", default="state", help="state (default), all, observer, ...")
    args = parser.parse_args()
    scenario = ring_network(args.nodes)
    modes = list(range(2, 2 + args.designs))

    start = time.perf_counter()
    sequential = [gain_of(scenario, m, args.approach) for m in modes]
    t_seq = time.perf_counter() - start

    start = time.perf_counter()
    with concurrent.futures.ThreadPoolExecutor(max_workers=args.threads) as pool:
        parallel = list(pool.map(lambda m: gain_of(scenario, m, args.approach), modes))
    t_par = time.perf_counter() - start

    assert parallel == sequential, "threads changed a result"
    print(f"{'mode':>4} {'lambda_p':>10} {'||F2||_F':>10}")
    for mode, lam, gain in sequential:
        print(f"{mode:>4} {lam:>10.5f} {gain:>10.4g}")
    print(f"{args.designs} designs of {args.nodes} nodes: sequential {t_seq:.2f} s, "
          f"{args.threads} threads {t_par:.2f} s ({t_par / t_seq:.2f}x)")


if __name__ == "__main__":
    main()
