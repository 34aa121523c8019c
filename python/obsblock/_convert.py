"""Reports as Python values: the ``--json`` text with its vectors and matrices
as numpy arrays.

The JSON schema (``docs/design-report.md``) writes complex numbers as
``[re, im]`` and matrices as lists of rows. Here, by key:

* complex vectors (eigenvalues, ``v_hat``, ``g``, poles, ...) become 1-D
  ``complex128`` arrays, complex scalars (``lambda_p``, ``lambda``) Python
  ``complex``;
* real matrices (``F2``, ``F1``, ``K``, factors, ``gain``) become 2-D
  ``float64`` arrays, real vectors 1-D ``float64`` arrays;
* ``leak_jacobian`` becomes a 2-D ``float64`` array for a real mode and a 2-D
  ``complex128`` array for a complex one;
* node-id lists (``actuators``, ``blocking_set``, ``cut``, ...) stay lists of
  1-based ``int``;
* ``None`` stays ``None``; everything else is as in the JSON.
"""

from __future__ import annotations

from typing import Any

import numpy as np

COMPLEX_VECTORS = frozenset({
    "eigenvalues", "lambda_d", "v_hat", "v_p", "g", "closed_loop_eigenvalues", "poles",
    "achieved_poles", "computed_poles", "requested_poles", "moved_modes",
})
COMPLEX_SCALARS = frozenset({"lambda_p", "lambda", "worst_mode_lambda"})
REAL_MATRICES = frozenset({"F2", "F1", "K", "left", "right", "gain"})
REAL_VECTORS = frozenset({"feedback", "mode_residuals", "relative_errors"})


def _complex_vector(value: list) -> np.ndarray:
    out = np.asarray(value, dtype=np.float64).reshape(-1, 2)
    return out[:, 0] + 1j * out[:, 1]


def _convert_value(key: str, value: Any) -> Any:
    if value is None:
        return None
    if key in COMPLEX_VECTORS and isinstance(value, list):
        return _complex_vector(value)
    if key in COMPLEX_SCALARS and isinstance(value, list):
        return complex(value[0], value[1])
    if key in REAL_MATRICES and isinstance(value, list):
        matrix = np.asarray(value, dtype=np.float64)
        return matrix if matrix.ndim == 2 else matrix.reshape(0, 0)
    if key in REAL_VECTORS and isinstance(value, list):
        return np.asarray(value, dtype=np.float64)
    if key == "leak_jacobian" and isinstance(value, list):
        entries = np.asarray(value, dtype=np.float64)
        return entries[..., 0] + 1j * entries[..., 1] if entries.ndim == 3 else entries
    return convert(value)


def convert(value: Any) -> Any:
    """A parsed report with vectors and matrices as numpy arrays (see the module
    docstring for the rules)."""
    if isinstance(value, dict):
        return {k: _convert_value(k, v) for k, v in value.items()}
    if isinstance(value, list):
        return [convert(v) for v in value]
    return value
