"""obsblock: observability-blocking control of network synchronization dynamics.

An adversary who reads a few compromised nodes of a linear synchronization
network can infer its whole state. obsblock computes feedback, from the nodes
the operator measures, that makes a chosen mode unobservable at the compromised
nodes while keeping the network's eigenstructure.

Example::

    import obsblock
    report = obsblock.design("paper")
    F2 = report["state_feedback"]["F2"]            # numpy array, actuators x nodes
    print(report["blocked_mode"]["lambda_p"])      # the hidden mode's eigenvalue
    print(report["verification"]["state_feedback"]["adversary_residual"])

Functions: :func:`design`, :func:`check`, :func:`simulate`, :func:`place`,
:func:`placement`; :class:`Scenario` builds scenarios from numpy or networkx.
Node ids and mode indices are 1-based, as in scenario files. Errors are
:class:`ObsblockError` (a ``ValueError``) and its subclasses.
"""

from ._api import builtin_names, check, design, place, placement, robustness, simulate
from ._errors import InfeasibleError, InternalError, ObsblockError, TooCostlyError
from ._obsblock import __version__
from ._scenario import Scenario

__all__ = [
    "InfeasibleError",
    "InternalError",
    "ObsblockError",
    "Scenario",
    "TooCostlyError",
    "__version__",
    "builtin_names",
    "check",
    "design",
    "place",
    "placement",
    "robustness",
    "simulate",
]
