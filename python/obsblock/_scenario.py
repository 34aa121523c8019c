"""Scenarios from Python data: a dict of the scenario file's shape, an edge array
(numpy), or a networkx graph.

Node ids are 1-based, as in scenario files: ``edges`` rows, ``actuators``,
``sensors`` and ``compromised`` name nodes ``1..n``. A networkx graph's nodes
are numbered ``1..n`` in ``graph.nodes`` order (or the order given by
``nodes=``), and its roles are given as networkx node labels.
"""

from __future__ import annotations

import copy
import json
import math
import os
from typing import Any, Iterable, Mapping, Optional, Sequence, Union

import numpy as np

from . import _obsblock


class Scenario:
    """A network with node roles and optional design and simulation settings: the
    content of a scenario file (schema in README.md, "Scenario files").

    Build one with :meth:`from_edges`, :meth:`from_networkx`, :meth:`from_dict`
    or :meth:`load`; every function of the package also takes a dict, a path or
    a built-in name directly.
    """

    def __init__(self, data: Mapping[str, Any]) -> None:
        self._data = copy.deepcopy(dict(data))

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> "Scenario":
        """A scenario from a dict of the scenario file's shape, validated."""
        text = _obsblock.scenario_json(json.dumps(_plain(data)), True)
        return cls(json.loads(text))

    @classmethod
    def load(cls, source: Union[str, "os.PathLike[str]"]) -> "Scenario":
        """A scenario file (JSON or edge list) or a built-in name (``"paper"``)."""
        return cls(json.loads(_obsblock.scenario_json(os.fspath(source), False)))

    @classmethod
    def from_edges(
        cls,
        n: int,
        edges: Any,
        weights: Optional[Sequence[float]] = None,
        directed: bool = False,
        actuators: Iterable[int] = (),
        sensors: Iterable[int] = (),
        compromised: Iterable[int] = (),
        name: Optional[str] = None,
        design: Optional[Mapping[str, Any]] = None,
        simulation: Optional[Mapping[str, Any]] = None,
    ) -> "Scenario":
        """A scenario from an ``(E, 2)`` integer array of 1-based node ids.

        ``weights`` (length ``E``) gives edge weights (default 1); with
        ``directed=True`` row ``[i, j]`` is the arc ``i -> j`` (node ``j``
        listens to node ``i``). ``design`` and ``simulation`` are the scenario
        file's sections of the same names.
        """
        array = np.asarray(edges)
        if array.size == 0:
            array = array.reshape(0, 2)
        if array.ndim != 2 or array.shape[1] != 2:
            raise _error(f"edges must be an (E, 2) array of 1-based node ids, not shape {array.shape}")
        if not np.issubdtype(array.dtype, np.integer):
            if not np.all(np.mod(array, 1) == 0):
                raise _error("edges must hold integer node ids (1-based)")
            array = array.astype(np.int64)
        rows: list = [[int(i), int(j)] for i, j in array]
        if weights is not None:
            w = np.asarray(weights, dtype=np.float64).reshape(-1)
            if w.shape[0] != len(rows):
                raise _error(f"weights has {w.shape[0]} entries but there are {len(rows)} edges")
            rows = [[i, j, float(x)] for (i, j), x in zip(rows, w)]
        data: dict = {
            "network": {"nodes": int(n), "directed": bool(directed), "edges": rows},
            "actuators": node_ids(actuators),
            "sensors": node_ids(sensors),
            "compromised": node_ids(compromised),
        }
        if name is not None:
            data["name"] = name
        if design is not None:
            data["design"] = dict(design)
        if simulation is not None:
            data["simulation"] = dict(simulation)
        return cls.from_dict(data)

    @classmethod
    def from_networkx(
        cls,
        graph: Any,
        actuators: Iterable[Any] = (),
        sensors: Iterable[Any] = (),
        compromised: Iterable[Any] = (),
        weight: Optional[str] = "weight",
        nodes: Optional[Sequence[Any]] = None,
        **kwargs: Any,
    ) -> "Scenario":
        """A scenario from a networkx ``Graph`` or ``DiGraph``.

        Nodes are numbered ``1..n`` in ``nodes`` order (default: ``graph.nodes``
        order); the roles are networkx node labels. Edge attribute ``weight``
        (default ``"weight"``, missing means 1; ``None`` ignores weights) gives
        the edge weights. Further keyword arguments go to :meth:`from_edges`.
        """
        order = list(graph.nodes) if nodes is None else list(nodes)
        index = {node: k + 1 for k, node in enumerate(order)}
        if len(index) != len(order):
            raise _error("nodes lists a node twice")

        def ids(labels: Iterable[Any], role: str) -> list:
            out = []
            for label in labels:
                if label not in index:
                    raise _error(f"{role}: {label!r} is not a node of the graph")
                out.append(index[label])
            return out

        edges, weights = [], []
        for u, v, attributes in graph.edges(data=True):
            if u not in index or v not in index:
                raise _error(f"edge ({u!r}, {v!r}) has a node missing from nodes")
            edges.append([index[u], index[v]])
            weights.append(1.0 if weight is None else float(attributes.get(weight, 1.0)))
        return cls.from_edges(
            len(order),
            np.asarray(edges, dtype=np.int64).reshape(-1, 2),
            weights=weights,
            directed=bool(graph.is_directed()),
            actuators=ids(actuators, "actuators"),
            sensors=ids(sensors, "sensors"),
            compromised=ids(compromised, "compromised"),
            **kwargs,
        )

    def to_dict(self) -> dict:
        """The scenario file's content (a copy)."""
        return copy.deepcopy(self._data)

    def to_json(self) -> str:
        """The scenario as scenario-file JSON text."""
        return json.dumps(self._data, indent=2)

    def save(self, path: Union[str, "os.PathLike[str]"]) -> None:
        """Write the scenario as a JSON scenario file."""
        with open(path, "w", encoding="utf-8") as f:
            f.write(self.to_json() + "\n")

    @property
    def nodes(self) -> int:
        """Number of nodes."""
        return int(self._data["network"]["nodes"])

    def __repr__(self) -> str:
        name = self._data.get("name")
        label = f" {name!r}" if name else ""
        edges = len(self._data["network"]["edges"])
        return f"<obsblock.Scenario{label}: {self.nodes} nodes, {edges} edges>"


def node_ids(values: Iterable[Any]) -> list:
    """A sequence or array of node ids as plain Python values (whole floats as ints)."""
    out = []
    for v in np.asarray(list(values)).reshape(-1).tolist():
        if isinstance(v, float) and v.is_integer():
            v = int(v)
        out.append(v)
    return out


def _plain(value: Any, where: str = "scenario") -> Any:
    """numpy scalars and arrays inside a dict as plain JSON values; a NaN or infinity (which
    JSON cannot hold) is an error naming its place."""
    if isinstance(value, Mapping):
        return {str(k): _plain(v, f"{where}.{k}") for k, v in value.items()}
    if isinstance(value, np.ndarray):
        return _plain(value.tolist(), where)
    if isinstance(value, (list, tuple)):
        return [_plain(v, f"{where}[{i}]") for i, v in enumerate(value)]
    if isinstance(value, np.generic):
        return _plain(value.item(), where)
    if isinstance(value, complex):
        return [_plain(value.real, where), _plain(value.imag, where)]
    if isinstance(value, float) and not math.isfinite(value):
        raise _error(f"{where} is {value}; every number in a scenario must be finite")
    return value


def _error(message: str) -> Exception:
    from ._errors import ObsblockError
    return ObsblockError(message)


def source(scenario: Any) -> tuple:
    """What the native calls take: ``(text, is_json)`` for a name, a path, a dict
    or a :class:`Scenario`."""
    if isinstance(scenario, Scenario):
        return json.dumps(_plain(scenario._data)), True
    if isinstance(scenario, Mapping):
        return json.dumps(_plain(scenario)), True
    if isinstance(scenario, (str, os.PathLike)):
        return os.fspath(scenario), False
    raise TypeError(
        "scenario must be a built-in name, a path, a dict of the scenario file's shape or an "
        f"obsblock.Scenario, not {type(scenario).__name__}"
    )
