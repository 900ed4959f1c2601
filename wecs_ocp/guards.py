"""Guards against NaN and Inf on the way into the solvers (IDAS, IPOPT, Newton).

A non-finite number that reaches IDAS or IPOPT makes it fail far from the cause ("invalid number
in NLP function", a step-size collapse); checked at the door, the message names the variable.
"""
from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from .errors import ParameterError


def check_finite(name: str, value: Any, labels: Sequence[str] | None = None, *, hint: str = "") -> np.ndarray:
    """``value`` as a float array, or a ParameterError naming the first NaN or Inf.

    Parameters
    ----------
    name : str
        What the value is, for the message (e.g. "simulate: initial state x0").
    value : array-like of float
        Numbers, any shape (a CasADi DM works too).
    labels : sequence of str, optional
        Names of the elements of the flattened value (e.g. ``dae.state_names``), for the message.
    hint : str
        What to try, appended to the message.

    Raises
    ------
    ParameterError
        ``value`` is not numeric, or holds a NaN or an Inf.
    """
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError(f"{name}: expected numbers, got {type(value).__name__} {str(value)[:80]}") from None
    bad = np.flatnonzero(~np.isfinite(arr.ravel()))
    if bad.size:
        k = int(bad[0])
        where = f" ({labels[k]})" if labels is not None and k < len(labels) else ""
        idx = tuple(int(i) for i in np.unravel_index(k, arr.shape)) if arr.ndim > 1 else k
        raise ParameterError(f"{name}: element {idx}{where} is {arr.ravel()[k]} ({bad.size} non-finite of {arr.size}); "
                             "expected finite numbers" + (f". {hint}" if hint else ""))
    return arr


def check_finite_mapping(name: str, values: Mapping[str, Any], *, hint: str = "") -> dict[str, np.ndarray]:
    """Every value of ``values`` checked by :func:`check_finite`, the key named in the message."""
    return {k: check_finite(f"{name} '{k}'", v, hint=hint) for k, v in values.items()}
