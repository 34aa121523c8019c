"""simulate(): numpy traces, and the adversary check: two initial states a multiple of vhat apart
give the same compromised outputs in closed loop, different ones in the open loop."""

from __future__ import annotations

import threading
import time

import numpy as np
import pytest

import obsblock


@pytest.mark.parametrize("name,approach,loop", [
    ("paper", None, "output"),
    ("paper", "output", "output"),
    ("paper", "observer", "observer"),
    ("paper-observer", None, "observer"),
    ("paper-distributed", None, "distributed"),
    ("paper", "open", "open"),
])
def test_the_adversary_cannot_tell_the_states_apart(name, approach, loop):
    s = obsblock.simulate(name, approach=approach, t_end=3.0, dt=0.05)
    assert s["approach"] == loop
    k = s["t"].shape[0]
    assert k == 61 and s["states"].shape == (11, k)
    runs = s["adversary"]["closed_loop_outputs"]
    assert runs.shape == (2, 4, k)
    check = s["adversary"]
    if loop != "open":
        assert check["max_output_difference"] < 1e-10
        assert np.max(np.abs(runs[0] - runs[1])) <= 1e-10 * np.max(np.abs(runs[0]))
    assert check["open_loop_output_difference"] > 1e-4
    assert s["design"]["blocked_mode"]["index"] == 2


def test_initial_state_and_observers():
    s = obsblock.simulate("paper-observer", t_end=2.0, dt=0.1, x0=np.ones(11))
    assert np.allclose(s["states"][:, 0], 1.0)
    assert s["estimation_errors"].shape == (1, 11, 21)
    assert s["estimation_error_norm"].shape == (1, 21)
    assert s["eigenvalues"]["closed_loop"].dtype == np.complex128
    assert isinstance(s["lambda_p"], complex)


def test_long_calls_release_the_gil():
    """While a design of a 300-node network runs in a thread, Python keeps running here."""
    n = 300
    edges = np.array([[k, k % n + 1] for k in range(1, n + 1)] + [[k, (k + 6) % n + 1] for k in range(1, n + 1, 3)])
    scenario = obsblock.Scenario.from_edges(n, edges, actuators=[1, 2, 3], sensors=[10, 20, 30],
                                            compromised=[150, 151])
    done = threading.Event()
    worker = threading.Thread(target=lambda: (obsblock.design(scenario, engine="dense"), done.set()))
    ticks = 0
    start = time.perf_counter()
    worker.start()
    while not done.is_set():
        ticks += 1
        time.sleep(0.001)
    elapsed = time.perf_counter() - start
    worker.join()
    # A call that held the GIL would let this loop run only at the 5 ms switch interval, if at
    # all; released, it ticks about once per millisecond for the whole design.
    assert elapsed > 0.02, "the design was too quick to tell"
    assert ticks > 0.3 * elapsed / 0.001, (ticks, elapsed)


def test_both_engines_simulate_the_same_state_feedback():
    runs = {engine: obsblock.simulate("paper", approach="state", engine=engine, nodes=[1, 7],
                                      t_end=5.0, dt=0.1)
            for engine in ("dense", "sparse")}
    dense, sparse = runs["dense"], runs["sparse"]
    assert sparse["engine"]["name"] == "sparse" and dense["engine"]["name"] == "dense"
    assert sparse["engine"]["propagation"] == "adaptive" and sparse["engine"]["steps"] > 0
    assert sparse["eigenvalues"] is None and dense["eigenvalues"] is not None
    assert list(sparse["state_nodes"]) == [1, 7] == list(dense["state_nodes"])
    assert sparse["states"].shape == dense["states"].shape == (2, 51)
    for key in ("states", "adversary_outputs", "inputs"):
        scale = np.max(np.abs(dense[key]))
        assert np.max(np.abs(sparse[key] - dense[key])) <= 1e-6 * scale, key
    for run in runs.values():
        assert run["adversary"]["max_output_difference"] < 1e-10
        assert run["adversary"]["open_loop_output_difference"] > 1e-5
    with pytest.raises(obsblock.ObsblockError, match="observer-based loops"):
        obsblock.simulate("paper", approach="observer", engine="sparse", t_end=1.0)
