"""design() and check() return the CLI's --json reports, key for key, with numpy arrays; dict,
file, edge-list, numpy and networkx inputs give the same designs."""

from __future__ import annotations

import json

import numpy as np
import pytest

import obsblock
from conftest import ROOT, cli_json, run_cli, stray_lists


def to_json_values(value):
    """The inverse of the package's conversion: numpy back to the JSON shapes."""
    if isinstance(value, dict):
        return {k: to_json_values(v) for k, v in value.items()}
    if isinstance(value, list):
        return [to_json_values(v) for v in value]
    if isinstance(value, np.ndarray):
        if np.iscomplexobj(value):
            return [[z.real, z.imag] for z in value.tolist()]
        return value.tolist()
    if isinstance(value, complex):
        return [value.real, value.imag]
    return value


CASES = [
    ("paper", []),
    ("paper-observer", []),
    ("paper-distributed", []),
    ("paper", ["--approach", "state", "--path", "sparse"]),
    ("paper", ["--mode-index", "3", "--backend", "nalgebra"]),
    ("paper", ["--lambda-p", "0.66", "--formula", "full", "--approach", "state"]),
    ("paper", ["--mode-index", "2,3", "--approach", "state", "--direction", "least-gain"]),
]


def options_of(flags):
    names = {"--approach": "approach", "--path": "engine", "--backend": "backend",
             "--mode-index": "mode_index", "--lambda-p": "lambda_p", "--formula": "formula",
             "--direction": "direction"}
    out = {}
    for flag, value in zip(flags[::2], flags[1::2]):
        key = names[flag]
        if key == "mode_index" and "," in value:
            out["block"] = [int(k) for k in value.split(",")]
        else:
            out[key] = int(value) if key == "mode_index" else float(value) if key == "lambda_p" else value
    return out


@pytest.mark.parametrize("name,flags", CASES)
def test_every_key_equals_the_cli_json(cli, name, flags):
    report = obsblock.design(name, **options_of(flags))
    assert to_json_values(report) == cli_json(cli, "design", name, *flags)
    assert stray_lists(report) == []


def test_f2_is_a_numpy_array_equal_to_the_cli(cli):
    f2 = obsblock.design("paper")["state_feedback"]["F2"]
    assert isinstance(f2, np.ndarray) and f2.dtype == np.float64 and f2.shape == (2, 11)
    expected = np.array(cli_json(cli, "design", "paper")["state_feedback"]["F2"])
    assert np.array_equal(f2, expected)


def test_complex_quantities_have_complex_dtype():
    report = obsblock.design("paper")
    assert report["eigenvalues"].dtype == np.complex128
    assert report["state_feedback"]["v_hat"].dtype == np.complex128
    assert isinstance(report["blocked_mode"]["lambda_p"], complex)
    assert abs(report["blocked_mode"]["lambda_p"] - 0.1983) < 1e-4
    # vhat vanishes at the blocking set, 1-based ids
    vhat = report["state_feedback"]["v_hat"]
    for node in report["blocked_mode"]["blocking_set"]:
        assert abs(vhat[node - 1]) < 1e-12


def test_check_equals_the_cli_json(cli):
    report = obsblock.check("paper")
    assert to_json_values(report) == cli_json(cli, "check", "paper")
    assert stray_lists(report) == []
    assert report["cutset"]["cut"] == [6]


def test_the_sparse_check_covers_the_slowest_modes_as_the_cli_does(cli):
    report = obsblock.check("paper", engine="sparse", slowest=4)
    assert to_json_values(report) == cli_json(
        cli, "check", "paper", "--engine", "sparse", "--slowest", "4"
    )
    assert report["engine"]["name"] == "sparse"
    assert report["engine"]["modes_computed"] == 4
    dense = obsblock.check("paper", engine="dense")
    assert dense["engine"]["whole_spectrum"]
    assert np.allclose(report["eigenvalues"], dense["eigenvalues"][:4], atol=1e-10)
    assert report["cutset"] == dense["cutset"]


def directed_er_1500(cli, tmp_path, sensors):
    """A random directed 1500-node network from the CLI's generator, its LU costlier than
    products."""
    path = tmp_path / "er.json"
    done = run_cli(cli, "generate", "--family", "er", "--directed", "--connected", "--nodes",
                   "1500", "--degree", "6", "--actuators", "3", "--sensors", str(sensors),
                   "--compromised", "2", "--seed", "7", "--out", str(path))
    assert done.returncode == 0, done.stderr
    return path


def test_a_directed_check_by_products_equals_the_cli_and_the_dense_check(cli, tmp_path):
    # A random directed network whose LU would cost more than the products' route: the sparse
    # check's Arnoldi on L and L^T, nothing factored.
    path = directed_er_1500(cli, tmp_path, sensors=2)
    report = obsblock.check(str(path), engine="sparse", slowest=6)
    assert to_json_values(report) == cli_json(
        cli, "check", str(path), "--engine", "sparse", "--slowest", "6"
    )
    assert report["engine"]["solver"] == "thick-restart Arnoldi by products"
    assert report["engine"]["proven_slowest"] == 1
    dense = obsblock.check(str(path), engine="dense")
    k = report["engine"]["modes_computed"]
    assert np.allclose(report["eigenvalues"], dense["eigenvalues"][:k], atol=1e-9 * dense["scale"])


def test_a_directed_design_by_products_equals_the_cli_and_the_dense_design(cli, tmp_path):
    # A random directed network whose LU would cost more than products: Arnoldi on L and L^T,
    # then GMRES for the bordered solves, nothing factored.
    path = directed_er_1500(cli, tmp_path, sensors=0)
    report = obsblock.design(str(path), engine="sparse", approach="state")
    assert to_json_values(report) == cli_json(
        cli, "design", str(path), "--engine", "sparse", "--approach", "state"
    )
    assert "GMRES" in report["engine"]["solver"]
    assert report["engine"]["work"]["cg_iterations"] > 0
    dense = obsblock.design(str(path), engine="dense", approach="state")
    a, b = report["blocked_mode"], dense["blocked_mode"]
    assert a["index"] == b["index"]
    assert np.allclose(a["lambda_p"], b["lambda_p"], rtol=1e-12, atol=0)
    g_sparse, g_dense = np.array(a["g"]), np.array(b["g"])
    assert np.linalg.norm(g_sparse - g_dense) <= 1e-9 * np.linalg.norm(g_dense)
    assert report["verification"]["state_feedback"]["passed"]
    # The LU path, asked for, designs the same.
    lu = obsblock.design(str(path), engine="sparse", approach="state", solver="lu")
    assert lu["engine"]["solver"] == "shift-invert Arnoldi + bordered sparse LU"
    g_lu = np.array(lu["blocked_mode"]["g"])
    assert np.linalg.norm(g_sparse - g_lu) <= 1e-9 * np.linalg.norm(g_lu)


def same_design(a, b):
    a, b = to_json_values(a), to_json_values(b)
    a.pop("scenario"), b.pop("scenario")
    return a == b


def test_dict_file_and_edge_list_inputs_give_the_same_design(tmp_path):
    by_name = obsblock.design("paper-observer")
    scenario = obsblock.Scenario.load("paper-observer")
    data = scenario.to_dict()
    assert same_design(obsblock.design(data), by_name)
    assert same_design(obsblock.design(scenario), by_name)
    path = tmp_path / "paper-observer.json"
    scenario.save(path)
    assert same_design(obsblock.design(str(path)), by_name)
    assert same_design(obsblock.design(path), by_name)
    edges = tmp_path / "paper-observer.edges"
    edges.write_text(
        "nodes 11\nactuators 1 2\nsensors 6 7 8\ncompromised 7 9 10 11\nedges\n"
        + "".join(f"{i} {j}\n" for i, j in data["network"]["edges"])
    )
    from_edges = obsblock.design(str(edges))
    assert np.array_equal(from_edges["state_feedback"]["F2"], by_name["state_feedback"]["F2"])


def paper_edges():
    example = json.loads((ROOT / "crates" / "obsblock" / "data" / "example-11.json").read_text())
    return np.array(example["edges"], dtype=np.int64)


def test_from_edges_and_from_networkx_match_the_builtin():
    nx = pytest.importorskip("networkx")
    edges = paper_edges()
    roles = dict(actuators=[1, 2], sensors=[6, 7, 8], compromised=[7, 9, 10, 11])
    builtin = obsblock.design("paper-observer", approach="state")
    from_numpy = obsblock.design(obsblock.Scenario.from_edges(11, edges, **roles), approach="state")
    assert np.allclose(from_numpy["state_feedback"]["F2"], builtin["state_feedback"]["F2"], atol=1e-12)
    graph = nx.Graph()
    graph.add_nodes_from(f"n{k}" for k in range(1, 12))
    graph.add_edges_from((f"n{i}", f"n{j}") for i, j in edges)
    label = lambda ids: [f"n{k}" for k in ids]  # noqa: E731
    from_graph = obsblock.Scenario.from_networkx(
        graph, actuators=label(roles["actuators"]), sensors=label(roles["sensors"]),
        compromised=label(roles["compromised"]))
    assert from_graph.nodes == 11
    report = obsblock.design(from_graph, approach="state")
    assert np.allclose(report["state_feedback"]["F2"], builtin["state_feedback"]["F2"], atol=1e-12)


def test_weighted_directed_edges_reach_the_design():
    # a weighted directed ring: complex modes, so the blocked mode is a conjugate pair
    n = 7
    edges = np.array([[k, k % n + 1] for k in range(1, n + 1)])
    weights = np.linspace(1.0, 2.0, n)
    scenario = obsblock.Scenario.from_edges(n, edges, weights=weights, directed=True,
                                            actuators=[1, 2, 3], compromised=[5])
    assert scenario.to_dict()["network"]["edges"][1] == [2, 3, weights[1]]
    report = obsblock.design(scenario, approach="state")
    assert report["directed"] is True
    assert abs(report["blocked_mode"]["lambda_p"].imag) > 0
    assert report["verification"]["state_feedback"]["passed"]


def test_feasibility_map_of_the_paper(cli):
    report = obsblock.check("paper")
    rows = report["feasibility"]
    assert [r["index"] for r in rows] == list(range(1, 12))
    slowest = rows[1]
    assert abs(slowest["lambda"] - 0.198316) < 1e-6
    # 2 actuators cannot block at the 4 compromised nodes; the cutset {6} can.
    assert slowest["gain_at_compromised"] is None
    assert "actuator" in slowest["compromised_reason"]
    assert slowest["gain_at_cutset"] > 0
    assert slowest["output_feedback_possible"] is True
    assert len(obsblock.check("paper", modes=3)["feasibility"]) == 3


def test_several_modes_from_the_scenario_dict():
    data = obsblock.Scenario.load("paper").to_dict()
    data["design"] = {"block": [0.1983, 0.6616]}
    report = obsblock.design(data, approach="state")
    assert [m["index"] for m in report["blocked_modes"]] == [2, 3]
    assert report["state_feedback"]["rank"] == 2
    for v, mode in zip(report["verification"]["state_feedback_per_mode"], report["blocked_modes"]):
        assert v["passed"]
        for node in report["compromised"]:
            assert abs(mode["v_hat"][node - 1]) < 1e-12


def test_block_and_direction_keywords():
    # A weighted path of 12 nodes: 4 actuators, 2 compromised, so dim null(N4) = 2.
    edges = np.array([[k, k + 1] for k in range(1, 12)])
    weights = np.linspace(0.5, 2.0, 11)
    scenario = obsblock.Scenario.from_edges(12, edges, weights=weights, actuators=[1, 4, 7, 10],
                                            compromised=[6, 12])
    gains = {}
    for direction in ["closest", "least-gain"]:
        report = obsblock.design(scenario, approach="state", block=[2, 3], direction=direction)
        assert [m["index"] for m in report["blocked_modes"]] == [2, 3]
        for mode in report["blocked_modes"]:
            assert mode["freedom"] == 2
            assert mode["direction"] == direction.replace("closest", "closest_to_v_p").replace("-", "_")
            g = mode["gain_by_direction"]
            assert g["least_gain"] <= g["closest_to_v_p"] * (1 + 1e-12)
        gains[direction] = report["blocked_modes"][0]["gain_by_direction"]
        one = obsblock.design(scenario, approach="state", mode_index=2, direction=direction)
        assert np.isclose(one["state_feedback"]["gain_norm"],
                          gains[direction]["least_gain" if direction != "closest" else "closest_to_v_p"])
    assert gains["closest"] == gains["least-gain"]
    with pytest.raises(obsblock.ObsblockError, match="direction must be one of closest, least-gain, least-leak"):
        obsblock.design(scenario, direction="smallest")
    with pytest.raises(obsblock.ObsblockError, match="not both"):
        obsblock.design(scenario, block=[2, 3], mode_index=2)
    with pytest.raises(obsblock.ObsblockError, match="1-based mode indices"):
        obsblock.design(scenario, block=2)


def test_one_output_feedback_blocks_several_modes():
    # The weighted path of 12 nodes with sensors 2, 3, 5, 8, 9: Lambda_D holds both blocked
    # eigenvalues, and (L + B F1 C_O) vhat_i = lambda_i vhat_i, recomputed here with numpy.
    edges = np.array([[k, k + 1] for k in range(1, 12)])
    weights = np.linspace(0.5, 2.0, 11)
    actuators, sensors, compromised = [1, 4, 7, 10], [2, 3, 5, 8, 9], [6, 12]
    scenario = obsblock.Scenario.from_edges(12, edges, weights=weights, actuators=actuators,
                                            sensors=sensors, compromised=compromised)
    report = obsblock.design(scenario, approach="output", block=[2, 3], full=True)
    output = report["output_feedback"]
    assert output["status"] == "ok"
    laplacian = np.zeros((12, 12))
    for (i, k), w in zip(edges - 1, weights):
        laplacian[[i, k], [k, i]] -= w
        laplacian[[i, k], [i, k]] += w
    b = np.zeros((12, 4))
    b[np.array(actuators) - 1, range(4)] = 1
    c_o = np.zeros((5, 12))
    c_o[range(5), np.array(sensors) - 1] = 1
    closed = laplacian + b @ output["F1"] @ c_o
    checks = report["verification"]["output_feedback_per_mode"]
    assert len(checks) == 2
    for mode, check in zip(report["blocked_modes"], checks):
        assert check["passed"]
        lam, vhat = mode["lambda_p"], mode["v_hat"]
        assert np.min(np.abs(output["lambda_d"] - lam)) < 1e-12
        residual = np.linalg.norm(closed @ vhat - lam * vhat) / np.linalg.norm(vhat)
        assert residual < 1e-12 * np.abs(laplacian).sum(axis=0).max()
        assert np.all(np.abs(vhat[np.array(compromised) - 1]) < 1e-12)


def test_block_count_chooses_the_least_gain_set(cli):
    report = obsblock.design("paper", approach="state", block_count=2, block_among=5)
    assert to_json_values(report) == cli_json(cli, "design", "paper", "--approach", "state",
                                              "--block-count", "2", "--block-among", "5")
    selection = report["mode_selection"]
    assert selection["method"] == "exact" and selection["sets_evaluated"] == 10
    assert [m["index"] for m in report["blocked_modes"]] == selection["ranked"][0]["modes"]
    assert np.isclose(report["state_feedback"]["gain_norm"], selection["ranked"][0]["gain"])
    with pytest.raises(obsblock.ObsblockError, match="not both"):
        obsblock.design("paper", block_count=2, mode_index=2)


def test_robustness_leak_jacobian_of_the_paper():
    # The first-order leak of the paper's design under edge-weight error, against a central
    # difference of the closed loop's eigenvector computed here with numpy.
    report = obsblock.design("paper", approach="state", robustness=True)
    state = report["state_feedback"]
    rb = state["robustness"]
    assert rb["mode"] == 2 and rb["worst_node"] in report["compromised"]
    jac = rb["leak_jacobian"]
    edges = np.array(rb["edges"]) - 1
    assert jac.shape == (len(report["compromised"]), len(edges)) and jac.dtype == np.float64
    n, compromised = report["nodes"], np.array(report["compromised"]) - 1
    b = np.zeros((n, len(report["actuators"])))
    b[np.array(report["actuators"]) - 1, range(b.shape[1])] = 1
    vhat = report["blocked_mode"]["v_hat"]
    v = vhat / np.linalg.norm(vhat)
    lam = report["blocked_mode"]["lambda_p"]

    def leak(weights):
        laplacian = np.zeros((n, n))
        for (i, k), w in zip(edges, weights):
            laplacian[[i, k], [k, i]] -= w
            laplacian[[i, k], [i, k]] += w
        values, vectors = np.linalg.eig(laplacian + b @ state["F2"])
        moved = vectors[:, np.argmin(np.abs(values - lam))]
        return (moved / np.vdot(v, moved))[compromised]

    ones = np.ones(len(edges))
    for e in range(len(edges)):
        step = np.zeros(len(edges))
        step[e] = 1e-6
        fd = (leak(ones + step) - leak(ones - step)) / 2e-6
        assert np.allclose(fd, jac[:, e], atol=1e-6 * np.abs(jac).max())
    assert np.isclose(rb["worst_case_leak"], np.abs(jac).sum(axis=1).max())
    top = rb["critical_edges"][0]
    assert np.isclose(top["sensitivity"], np.abs(jac[:, top["edge"] - 1]).max())
    # The sparse engine reports the same Jacobian (its own bordered solves).
    sparse = obsblock.design("paper", approach="state", robustness=True, engine="sparse")
    srb = sparse["state_feedback"]["robustness"]
    assert np.allclose(srb["leak_jacobian"], jac, atol=1e-9 * np.abs(jac).max())
    assert np.isclose(srb["worst_case_leak"], rb["worst_case_leak"], rtol=1e-9)


def test_robustness_monte_carlo_against_the_cli(cli):
    run = obsblock.robustness("paper", relative_error=1e-3, samples=20, seed=5)
    assert to_json_values(run["monte_carlo"]) == cli_json(
        cli, "robustness", "paper", "--relative-error", "1e-3", "--samples", "20", "--seed", "5"
    )["monte_carlo"]
    mc = run["monte_carlo"]
    assert mc["observed"].shape == (20,) and mc["max"] == mc["observed"].max()
    rb = run["design"]["state_feedback"]["robustness"]
    assert np.isclose(mc["first_order_bound"], 1e-3 * rb["worst_case_leak"])
    assert mc["max"] <= mc["first_order_bound"] * 1.01
    view = mc["worst_sample_view"]
    assert view["closed_loop"].shape == view["times"].shape
    assert 0 < view["peak"] == view["closed_loop"].max() < view["open_loop_peak"]
    with pytest.raises(obsblock.ObsblockError, match="state or output"):
        obsblock.robustness("paper", approach="all", samples=5)
    with pytest.raises(obsblock.ObsblockError, match="positive whole number"):
        obsblock.robustness("paper", samples=0)
