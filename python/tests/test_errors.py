"""Bad input raises ValueError (ObsblockError) with the library's message, the same one the CLI
prints; an infeasible design raises InfeasibleError carrying the report; nothing crashes."""

from __future__ import annotations

import math

import pytest

import obsblock

from conftest import run_cli

# (python call, the same request as CLI arguments)
BAD = [
    (lambda: obsblock.design("paper", mode_index=99), ["design", "paper", "--mode-index", "99"]),
    (lambda: obsblock.design("paper", mode_index=0), ["design", "paper", "--mode-index", "0"]),
    (lambda: obsblock.design("paper", sensors=[3, 3]), ["design", "paper", "--sensors", "3,3"]),
    (lambda: obsblock.design("paper", sensors=[12]), ["design", "paper", "--sensors", "12"]),
    (lambda: obsblock.design("no-such-scenario"), ["design", "no-such-scenario"]),
    (lambda: obsblock.design("paper-observer", approach="observer", engine="sparse"),
     ["design", "paper-observer", "--approach", "observer", "--path", "sparse"]),
]


def cli_message(cli, args):
    done = run_cli(cli, *args)
    assert done.returncode == 2, done.stderr
    first = done.stderr.strip().splitlines()[0]
    assert first.startswith("obsblock: error: ")
    return first[len("obsblock: error: "):]


@pytest.mark.parametrize("call,args", BAD)
def test_bad_input_raises_value_error_with_the_cli_message(cli, call, args):
    with pytest.raises(ValueError) as info:
        call()
    assert isinstance(info.value, obsblock.ObsblockError)
    assert info.value.kind == "bad_input"
    assert info.value.message == cli_message(cli, args)


@pytest.mark.parametrize("call,words", [
    (lambda: obsblock.design("paper", approach="bogus"), "approach must be one of"),
    (lambda: obsblock.design("paper", engine="gpu"), "engine must be one of"),
    (lambda: obsblock.design("paper", backend="lapack"), "backend must be one of"),
    (lambda: obsblock.design("paper", blocking="here"), "blocking must be one of"),
    (lambda: obsblock.design("paper", mode_index=2, lambda_p=0.2), "not both"),
    (lambda: obsblock.design("paper", lambda_p=math.nan), "finite"),
    (lambda: obsblock.design("paper", lambda_p=math.inf), "finite"),
    (lambda: obsblock.design("paper", lu_flop_limit=-1), "LU operation limit"),
    (lambda: obsblock.design("paper", solver="fast"), "solver must be one of auto, products, lu"),
    (lambda: obsblock.check("paper", dense_flop_limit=math.nan), "dense operation limit"),
    (lambda: obsblock.simulate("paper", dense_flop_limit=0), "dense operation limit"),
    (lambda: obsblock.design({"network": {"nodes": 2, "edges": [[1, 5]]}, "actuators": [1],
                              "compromised": [2]}), "out of range"),
    (lambda: obsblock.design({"network": 3}), "scenario"),
    (lambda: obsblock.simulate("paper", dt=0.0), "step"),
    (lambda: obsblock.simulate("paper", x0=[1.0, 2.0]), "11 nodes"),
    (lambda: obsblock.simulate("paper", x0="sideways"), "x0 must be"),
    (lambda: obsblock.place([[1, 2]], [[1]], [-1]), "square"),
    (lambda: obsblock.place([[0, 1], [0, 0]], [[0], [1]], [-1]), "poles"),
    (lambda: obsblock.place([[0, 1], [0, 0]], [[0], [1]], [-1 + 1j, -2]), "conjugate"),
    (lambda: obsblock.place([[math.nan, 1], [0, 0]], [[0], [1]], [-1, -2]), "NaN"),
    (lambda: obsblock.place([[1j, 1], [0, 0]], [[0], [1]], [-1, -2]), "must be real"),
    (lambda: obsblock.design("paper", lambda_p="x"), "lambda_p must be a number"),
    (lambda: obsblock.Scenario.from_edges(3, [[1, 2, 3]]), "(E, 2)"),
    (lambda: obsblock.Scenario.from_edges(3, [[1, 2], [2, 3]], weights=[math.nan, 1.0],
                                          actuators=[1], compromised=[3]), "edges[0][2] is nan"),
    (lambda: obsblock.design({"network": {"nodes": 3, "edges": [[1, 2, math.inf], [2, 3]]},
                              "actuators": [1], "compromised": [3]}), "must be finite"),
])
def test_bad_input_names_what_is_wrong(call, words):
    with pytest.raises(obsblock.ObsblockError) as info:
        call()
    assert words in str(info.value), str(info.value)


def test_a_dense_run_above_its_budget_is_refused_before_it_starts(cli):
    # The estimate, not the size, decides: a budget of 1000 operations refuses the paper's 11
    # nodes, with the CLI's message and the flag that raises it.
    for call, args in [
        (lambda: obsblock.design("paper", dense_flop_limit=1e3), ["design", "paper"]),
        # (`check` on the automatic engine takes the sparse one instead.)
        (
            lambda: obsblock.check("paper", engine="dense", dense_flop_limit=1e3),
            ["check", "paper", "--engine", "dense"],
        ),
        (lambda: obsblock.simulate("paper", dense_flop_limit=1e3), ["simulate", "paper"]),
    ]:
        with pytest.raises(obsblock.TooCostlyError) as info:
            call()
        assert info.value.kind == "too_costly"
        assert "--dense-flop-limit" in info.value.hint
        assert info.value.message == cli_message(cli, [*args, "--dense-flop-limit", "1e3"])


def test_an_unknown_option_is_a_type_error():
    with pytest.raises(TypeError):
        obsblock.design("paper", colour="blue")
    with pytest.raises(TypeError):
        obsblock.design(42)


def test_infeasible_design_carries_the_report():
    with pytest.raises(obsblock.InfeasibleError) as info:
        obsblock.design("paper-observer", approach="output")
    error = info.value
    assert isinstance(error, ValueError) and error.kind == "infeasible"
    assert "Corollary 2" in error.message
    report = error.report
    assert report["output_feedback"]["status"] == "infeasible"
    assert report["output_feedback"]["kind"] == "sensors_miss_blocked_eigenvector"
    assert report["error"]["kind"] == "infeasible"


def test_hints_are_kept():
    with pytest.raises(obsblock.ObsblockError) as info:
        obsblock.design("no-such-scenario")
    assert "paper" in info.value.hint
    assert "hint:" in str(info.value)
