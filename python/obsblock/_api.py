"""The package's functions: design, check, simulate, place, placement.

Each calls one function of the Rust library (``obsblock::pipeline``) with the
GIL released; the options are the ``obsblock`` command's flags, with the same
words and the same defaults.
"""

from __future__ import annotations

import json
from typing import Any, Optional, Sequence, Union

import numpy as np

from . import _obsblock
from ._convert import convert
from ._errors import ObsblockError
from ._scenario import node_ids, source

Number = Union[int, float, complex]


def _lambda(value: Optional[Number]) -> Optional[tuple]:
    if value is None:
        return None
    try:
        z = complex(value)
    except (TypeError, ValueError):
        raise ObsblockError(f"lambda_p must be a number (complex allowed), not {value!r}") from None
    return (z.real, z.imag)


def _ids(values: Optional[Sequence[int]], what: str = "sensors") -> Optional[list]:
    if values is None:
        return None
    out = node_ids(values)
    for v in out:
        if not isinstance(v, int) or isinstance(v, bool) or v < 0:
            raise ObsblockError(f"{what} must be 1-based node ids, not {v!r}")
    return out


def _indices(values: Optional[Sequence[int]]) -> Optional[list]:
    if values is None:
        return None
    if isinstance(values, (str, bytes)) or not hasattr(values, "__iter__"):
        raise ObsblockError(f"block must be a list of 1-based mode indices, not {values!r}")
    return [_index(v, "block") for v in values]


def _index(value: Optional[int], name: str) -> Optional[int]:
    if value is None:
        return None
    if isinstance(value, bool) or int(value) != value or value < 0:
        raise ObsblockError(f"{name} must be a 1-based index, not {value!r}")
    return int(value)


def design(
    scenario: Any,
    *,
    approach: Optional[str] = None,
    engine: Optional[str] = None,
    path: Optional[str] = None,
    backend: Optional[str] = None,
    mode_index: Optional[int] = None,
    lambda_p: Optional[Number] = None,
    block: Optional[Sequence[int]] = None,
    block_count: Optional[int] = None,
    block_among: Optional[int] = None,
    blocking: Optional[str] = None,
    sensors: Optional[Sequence[int]] = None,
    direction: Optional[str] = None,
    formula: Optional[str] = None,
    full: bool = False,
    robustness: bool = False,
    lu_flop_limit: Optional[float] = None,
    dense_flop_limit: Optional[float] = None,
    solver: Optional[str] = None,
) -> dict:
    """Design observability-blocking controllers for a scenario.

    Args:
        scenario: a built-in name (``"paper"``), a path to a scenario file (JSON
            or edge list), a dict of the scenario file's shape, or a
            :class:`obsblock.Scenario`.
        approach: ``"all"`` (default), ``"state"``, ``"output"``,
            ``"observer"``, ``"distributed"``.
        engine: ``"auto"`` (default), ``"dense"``, ``"sparse"``; ``path`` is
            the CLI's other name for it. Same answer, other speed.
        backend: ``"faer"`` (default) or ``"nalgebra"`` for the dense steps.
        mode_index: block the k-th eigenvalue of L (1-based, ascending by real
            part). Default: the slowest simple mode other than 0.
        lambda_p: block the eigenvalue nearest this number (complex allowed).
        block: several modes blocked at once by one state feedback, as 1-based
            indices (``[2, 3]``; the CLI's ``--mode-index 2,3``). By value: the
            scenario's ``design.block``.
        block_count, block_among: block ``block_count`` modes chosen for the
            least joint ``||F2||_F`` among the slowest ``block_among`` (default
            twice as many) simple nonzero modes; ``report["mode_selection"]``
            ranks the best sets. Dense engine.
        blocking: ``"auto"``, ``"compromised"`` or ``"cutset"``.
        sensors: sensor nodes (1-based) instead of the scenario's.
        direction: how to choose the blocked eigenvector when there is freedom
            (``dim null(N4) > 1``): ``"closest"`` (default, nearest the open-loop
            eigenvector), ``"least-gain"`` (least ``||F2||_F``) or ``"least-leak"``
            (least worst-case leak under edge-weight error, searched; one mode,
            dense engine: ``leak_by_direction``); each mode's
            ``gain_by_direction`` gives both rules' gains.
        formula: ``"low-rank"`` (default) or ``"full"``.
        full: give gains and vectors in full above 10000 nodes too.
        robustness: add each gain's leak under edge-weight error
            (``report["state_feedback"]["robustness"]``: the leak Jacobian, its
            worst case, the critical edges; first order, controller fixed).
            Both engines.
        lu_flop_limit: sparse engine, directed networks: factor (shift-invert
            Arnoldi, bordered LU) while one LU is estimated within this many
            operations and within the work of 1000 Arnoldi steps by products;
            beyond, Arnoldi and preconditioned GMRES by products alone (``0``:
            always). A mode by value needs the LU and is refused beyond it.
        dense_flop_limit: dense engine: refuse a design estimated to cost more
            operations than this (default 2e12, about a minute on 2 cores).
        solver: sparse engine: ``"auto"`` (default: the rule of
            ``lu_flop_limit``), ``"products"`` (products with L alone, a mode by
            index) or ``"lu"`` (shift-invert Arnoldi and a bordered sparse LU,
            within the LU limits). Same answer, other speed.

    Returns:
        The report of ``obsblock design --json`` (every key; schema in
        ``docs/design-report.md``) with vectors and matrices as numpy arrays:
        ``report["state_feedback"]["F2"]`` is the ``q x n`` gain.

    Raises:
        ObsblockError: bad input (a ``ValueError``).
        InfeasibleError: no approach could be designed; ``.report`` says why.
        TooCostlyError: refused before computing (too costly).
    """
    if engine is not None and path is not None and engine != path:
        raise ObsblockError("engine and path are the same option; give one")
    text, is_json = source(scenario)
    report = _obsblock.design(
        text,
        is_json,
        approach=approach,
        engine=engine if engine is not None else path,
        backend=backend,
        mode_index=_index(mode_index, "mode_index"),
        lambda_p=_lambda(lambda_p),
        block=_indices(block),
        block_count=_index(block_count, "block_count"),
        block_among=_index(block_among, "block_among"),
        blocking=blocking,
        sensors=_ids(sensors),
        direction=direction,
        formula=formula,
        full=bool(full),
        robustness=bool(robustness),
        lu_flop_limit=_limit(lu_flop_limit),
        dense_flop_limit=_limit(dense_flop_limit),
        solver=solver,
    )
    return convert(json.loads(report))


def check(
    scenario: Any,
    *,
    backend: Optional[str] = None,
    dense_flop_limit: Optional[float] = None,
    modes: Optional[int] = None,
    engine: Optional[str] = None,
    slowest: Optional[int] = None,
    lu_flop_limit: Optional[float] = None,
    solver: Optional[str] = None,
) -> dict:
    """What a scenario allows before designing: the report of ``obsblock check
    --json`` (spectrum and gaps, PBH controllability and observability margins,
    actuators needed, the minimum cutset, and the feasibility map ``feasibility``:
    per mode, the gain of blocking it alone at the compromised nodes and at a
    cutset, how visible it is today, and whether output feedback may block it),
    with arrays as in :func:`design`. ``dense_flop_limit`` as for :func:`design`;
    ``modes``: the feasibility map covers the ``modes`` slowest modes (default:
    every mode up to 200 nodes, none above; dense engine). ``engine``:
    ``"auto"`` (default: dense while its cost is within ``dense_flop_limit``),
    ``"dense"`` (the whole spectrum) or ``"sparse"`` (the ``slowest`` slowest
    modes, default 10, at any size; ``report["engine"]`` says which and how much
    of the spectrum the gaps and margins cover); ``lu_flop_limit``: directed
    networks on the sparse engine are checked by shift-invert Arnoldi on a sparse
    LU while one factorization is estimated within this many operations (and
    within the work of 1000 Arnoldi steps by products), and by Arnoldi with
    products alone beyond (``0``: always); ``solver`` (``"auto"``,
    ``"products"``, ``"lu"``) as for :func:`design`."""
    text, is_json = source(scenario)
    out = _obsblock.check(
        text,
        is_json,
        backend=backend,
        dense_flop_limit=_limit(dense_flop_limit),
        modes=modes,
        engine=engine,
        slowest=slowest,
        lu_flop_limit=_limit(lu_flop_limit),
        solver=solver,
    )
    return convert(json.loads(out))


def simulate(
    scenario: Any,
    *,
    approach: Optional[str] = None,
    backend: Optional[str] = None,
    mode_index: Optional[int] = None,
    lambda_p: Optional[Number] = None,
    block: Optional[Sequence[int]] = None,
    block_count: Optional[int] = None,
    block_among: Optional[int] = None,
    blocking: Optional[str] = None,
    sensors: Optional[Sequence[int]] = None,
    direction: Optional[str] = None,
    t_end: Optional[float] = None,
    dt: Optional[float] = None,
    x0: Any = None,
    nodes: Optional[Sequence[int]] = None,
    engine: Optional[str] = None,
    dense_flop_limit: Optional[float] = None,
) -> dict:
    """Design, close the loop, simulate it, and run the adversary check.

    Args:
        approach: ``"auto"`` (default: distributed observers when the scenario
            gives local sensors, else output feedback when it exists, else the
            observer-based loop when there is one, else state feedback),
            ``"output"``, ``"state"`` (``u = -F2 x``), ``"observer"``,
            ``"distributed"``, ``"open"`` (no control).
        engine: ``"dense"`` (exact propagation, every loop, up to 4000
            states), ``"sparse"`` (the sparse design and adaptive integration
            over the sparse Laplacian: output or state feedback at any size), or
            ``"auto"`` (default: dense while the loop has observers or exact
            propagation fits, else sparse).
        nodes: the nodes (1-based) whose states the trace keeps; default every
            node on the dense engine, and on the sparse engine the compromised,
            actuated and sensed nodes and 8 more spread over the network.
        t_end, dt: end time and sample step (default: the scenario's, else 10
            and 0.01).
        x0: the initial state: an array of n values, or ``"ramp"`` (1..n, the
            paper's), ``"ones"``, ``"random"`` (seeded); default the
            scenario's, else the ramp.
        backend, mode_index, lambda_p, block, block_count, block_among, blocking,
            sensors, direction, dense_flop_limit: as
            for :func:`design` (the design runs on the dense engine, with full
            gains, for the approach the loop needs; the budget also bounds the
            exact propagation).

    Returns:
        A dict of numpy arrays, samples along the last axis: ``t`` (K,),
        ``states`` (one row per node of ``state_nodes``, 1-based),
        ``estimation_errors`` (observers, n, K; n is 0 when ``nodes`` is given),
        ``estimation_error_norm`` (observers, K), ``inputs``,
        ``operator_outputs`` and ``adversary_outputs`` (rows per node);
        ``adversary``: the check (two initial states ``shift * vhat`` apart):
        ``max_output_difference`` (relative, closed loop),
        ``open_loop_output_difference``, ``operator_output_difference``,
        ``state_difference``, ``shift``, per-sample ``gap`` and
        ``open_loop_gap``, and both runs' compromised outputs
        ``closed_loop_outputs`` / ``open_loop_outputs`` (2, m, K);
        ``eigenvalues`` (``open_loop``, ``closed_loop``; ``None`` on the sparse
        engine), ``engine`` (``name``, ``chosen_because``, ``propagation``, and
        the adaptive integrator's ``rtol``, ``atol``, ``max_step``, ``steps``,
        ``rejected_steps``, ``products``), ``lambda_p``,
        ``convergence_time``, ``approach`` (the loop that ran) and ``design``
        (the report, as :func:`design` returns it).
    """
    text, is_json = source(scenario)
    start, values = None, None
    if isinstance(x0, str):
        start = x0
    elif x0 is not None:
        values = np.asarray(x0, dtype=np.float64).reshape(-1).tolist()
    out = _obsblock.simulate(
        text,
        is_json,
        approach=approach,
        engine=engine,
        backend=backend,
        mode_index=_index(mode_index, "mode_index"),
        lambda_p=_lambda(lambda_p),
        block=_indices(block),
        block_count=_index(block_count, "block_count"),
        block_among=_index(block_among, "block_among"),
        blocking=blocking,
        sensors=_ids(sensors),
        direction=direction,
        t_end=None if t_end is None else float(t_end),
        dt=None if dt is None else float(dt),
        x0=start,
        x0_values=values,
        nodes=_ids(nodes, "nodes"),
        dense_flop_limit=_limit(dense_flop_limit),
    )
    out["design"] = convert(json.loads(out["design"]))
    out["engine"] = json.loads(out["engine"])
    return out


def robustness(
    scenario: Any,
    *,
    approach: Optional[str] = None,
    backend: Optional[str] = None,
    mode_index: Optional[int] = None,
    lambda_p: Optional[Number] = None,
    block: Optional[Sequence[int]] = None,
    blocking: Optional[str] = None,
    sensors: Optional[Sequence[int]] = None,
    direction: Optional[str] = None,
    relative_error: Optional[float] = None,
    samples: Optional[int] = None,
    seed: Optional[int] = None,
    dense_flop_limit: Optional[float] = None,
) -> dict:
    """How fast the blocking leaks when the true edge weights differ from the model's.

    Designs the gain (as :func:`design` with ``robustness=True``, dense engine), then
    perturbs every weight to ``w (1 + relative_error u)``, ``u`` uniform in ``[-1, 1]``,
    ``samples`` times, and measures how much of the blocked mode the compromised nodes see.

    Args:
        scenario: as for :func:`design`.
        approach: ``"state"`` (default) or ``"output"``: whose gain is held fixed.
        relative_error: in ``(0, 1)``; default ``0.01``.
        samples: perturbed networks (default 200), one dense eigendecomposition each.
        seed: seed of the draws (default 1).
        backend, mode_index, lambda_p, block, blocking, sensors, direction,
        dense_flop_limit: as for :func:`design`.

    Returns:
        ``{"design": <design report>, "monte_carlo": {"first_order_bound", "max",
        "median", "max_over_bound", "above_bound", "observed", "worst_sample_view",
        ...}}`` (the JSON of ``obsblock robustness --json``), ``observed`` and the
        worst sample's simulated view (``times``, ``closed_loop``, ``open_loop``) as
        numpy arrays.
    """
    text, is_json = source(scenario)
    out = json.loads(_obsblock.robustness(
        text,
        is_json,
        approach=approach,
        backend=backend,
        mode_index=_index(mode_index, "mode_index"),
        lambda_p=_lambda(lambda_p),
        block=_indices(block),
        blocking=blocking,
        sensors=_ids(sensors),
        direction=direction,
        relative_error=None if relative_error is None else float(relative_error),
        samples=_count(samples),
        seed=None if seed is None else int(seed),
        dense_flop_limit=_limit(dense_flop_limit),
    ))
    out["design"] = convert(out["design"])
    mc = out["monte_carlo"]
    mc["observed"] = np.asarray(mc["observed"], dtype=np.float64)
    mc["worst_weights"] = np.asarray(mc["worst_weights"], dtype=np.float64)
    view = mc["worst_sample_view"]
    if view is not None:
        for key in ("times", "closed_loop", "open_loop"):
            view[key] = np.asarray(view[key], dtype=np.float64)
    return out


def _count(samples: Optional[int]) -> Optional[int]:
    if samples is None:
        return None
    if isinstance(samples, bool) or int(samples) != samples or samples < 1:
        raise ObsblockError(f"samples must be a positive whole number, not {samples!r}")
    return int(samples)


def _limit(value: Optional[float]) -> Optional[float]:
    return None if value is None else float(value)


def _system(a: Any, b: Any, poles: Any) -> tuple:
    a, b = np.asarray(a), np.asarray(b)
    if np.iscomplexobj(a) or np.iscomplexobj(b):
        raise ObsblockError("A and B must be real: obsblock places poles for real systems")
    a = np.ascontiguousarray(a, dtype=np.float64)
    b = np.ascontiguousarray(b, dtype=np.float64)
    if b.ndim == 1:
        b = b.reshape(-1, 1)
    if a.ndim != 2 or b.ndim != 2:
        raise ObsblockError(f"A and B must be matrices, not arrays of shape {a.shape} and {b.shape}")
    p = np.ascontiguousarray(np.asarray(poles).reshape(-1), dtype=np.complex128)
    return a, b, p


def placement(a: Any, b: Any, poles: Any, *, partial: bool = False,
              backend: Optional[str] = None) -> dict:
    """Pole placement with its diagnostics: the report of ``obsblock place
    --json`` (``gain``, ``computed_poles``, ``relative_errors``,
    ``max_rel_error``, ``eigenvector_condition``, ``warnings``, ``partial``,
    ...) with arrays as in :func:`design`. See :func:`place`."""
    a, b, p = _system(a, b, poles)
    return convert(json.loads(_obsblock.place(a, b, p, partial=bool(partial), backend=backend)))


def place(a: Any, b: Any, poles: Any, *, partial: bool = False,
          backend: Optional[str] = None) -> np.ndarray:
    """A gain ``K`` with ``eig(A - B K) = poles`` (python-control's convention).

    Args:
        a: the ``n x n`` state matrix (real).
        b: the ``n x q`` input matrix (real).
        poles: the poles (complex ones in conjugate pairs).
        partial: move only the ``len(poles)`` slowest modes of ``A`` (largest
            real parts) and keep every other mode.
        backend: ``"faer"`` (default) or ``"nalgebra"``.

    Returns:
        ``K`` as a ``q x n`` float array: :func:`placement`'s ``gain``, which
        also gives the diagnostics.
    """
    return placement(a, b, poles, partial=partial, backend=backend)["gain"]


def builtin_names() -> list:
    """The built-in scenario names (``"paper"``, ...)."""
    return list(_obsblock.builtin_names())
