"""Type stubs of the native module (python/src). Use the package's functions
(obsblock.design, ...), which take richer arguments and convert the results."""

from typing import Optional

import numpy as np
import numpy.typing as npt

__version__: str

def design(
    scenario_text: str,
    is_json: bool,
    *,
    approach: Optional[str] = None,
    engine: Optional[str] = None,
    backend: Optional[str] = None,
    mode_index: Optional[int] = None,
    lambda_p: Optional[tuple[float, float]] = None,
    block: Optional[list[int]] = None,
    block_count: Optional[int] = None,
    block_among: Optional[int] = None,
    blocking: Optional[str] = None,
    sensors: Optional[list[int]] = None,
    direction: Optional[str] = None,
    formula: Optional[str] = None,
    full: bool = False,
    robustness: bool = False,
    lu_flop_limit: Optional[float] = None,
    dense_flop_limit: Optional[float] = None,
    solver: Optional[str] = None,
) -> str: ...
def check(
    scenario_text: str,
    is_json: bool,
    *,
    backend: Optional[str] = None,
    dense_flop_limit: Optional[float] = None,
    modes: Optional[int] = None,
    engine: Optional[str] = None,
    slowest: Optional[int] = None,
    lu_flop_limit: Optional[float] = None,
    solver: Optional[str] = None,
) -> str: ...
def simulate(
    scenario_text: str,
    is_json: bool,
    *,
    approach: Optional[str] = None,
    engine: Optional[str] = None,
    backend: Optional[str] = None,
    mode_index: Optional[int] = None,
    lambda_p: Optional[tuple[float, float]] = None,
    block: Optional[list[int]] = None,
    block_count: Optional[int] = None,
    block_among: Optional[int] = None,
    blocking: Optional[str] = None,
    sensors: Optional[list[int]] = None,
    direction: Optional[str] = None,
    t_end: Optional[float] = None,
    dt: Optional[float] = None,
    x0: Optional[str] = None,
    x0_values: Optional[list[float]] = None,
    nodes: Optional[list[int]] = None,
    dense_flop_limit: Optional[float] = None,
) -> dict: ...
def robustness(
    scenario_text: str,
    is_json: bool,
    *,
    approach: Optional[str] = None,
    backend: Optional[str] = None,
    mode_index: Optional[int] = None,
    lambda_p: Optional[tuple[float, float]] = None,
    block: Optional[list[int]] = None,
    blocking: Optional[str] = None,
    sensors: Optional[list[int]] = None,
    direction: Optional[str] = None,
    relative_error: Optional[float] = None,
    samples: Optional[int] = None,
    seed: Optional[int] = None,
    dense_flop_limit: Optional[float] = None,
) -> str: ...
def place(
    a: npt.NDArray[np.float64],
    b: npt.NDArray[np.float64],
    poles: npt.NDArray[np.complex128],
    *,
    partial: bool = False,
    backend: Optional[str] = None,
) -> str: ...
def scenario_json(scenario_text: str, is_json: bool) -> str: ...
def builtin_names() -> list[str]: ...
