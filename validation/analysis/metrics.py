"""A scene's metrics: the value at a dotted path, and the drift a figure may show against history."""
from __future__ import annotations

from validation.spec.gates import Gate

#: Drift allowed against history for a figure without a gate tolerance: absolute + relative to the
#: baseline (choice of this project: the runs are deterministic, so any real change shows).
DEFAULT_ABS_TOLERANCE = 1e-9
DEFAULT_REL_TOLERANCE = 1e-6


def lookup(metrics: dict, path: str):
    """The value at a dotted path in a nested dict (None if absent)."""
    node = metrics
    for part in path.split("."):
        if isinstance(node, dict) and part in node:
            node = node[part]
        else:
            return None
    return node



def tolerance(gate: Gate | None, baseline: float) -> float:
    """Drift allowed for a figure: its gate's tolerance, else the default (absolute + relative)."""
    if gate is not None and gate.tolerance is not None:
        return gate.tolerance
    return DEFAULT_ABS_TOLERANCE + DEFAULT_REL_TOLERANCE * abs(baseline)
