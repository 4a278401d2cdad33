"""Argument checks shared by the road modules.

Every error names the offending argument and its value, so a bad configuration is found where it
is written, not several calls later.
"""

from __future__ import annotations

import math
from collections.abc import Collection

import numpy as np


def finite(name: str, value: float) -> float:
    """Return ``value`` as a float, or raise if it is not a finite real number.

    Parameters
    ----------
    name : str
        Argument name used in the error message.
    value : float
        Value to check.

    Returns
    -------
    float
        ``float(value)``.

    Raises
    ------
    TypeError
        If ``value`` is not a real number (``bool`` is rejected too).
    ValueError
        If ``value`` is NaN or infinite.
    """
    # bool is an int subclass; True as a length is always a mistake.
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise TypeError(f"{name} must be a real number, got {value!r}")
    result = float(value)
    if not math.isfinite(result):
        raise ValueError(f"{name} must be finite, got {value!r}")
    return result


def positive(name: str, value: float) -> float:
    """Return ``value`` as a float, or raise ``ValueError`` unless it is finite and > 0.

    Parameters
    ----------
    name : str
        Argument name used in the error message.
    value : float
        Value to check.

    Returns
    -------
    float
        ``float(value)``.
    """
    result = finite(name, value)
    if result <= 0.0:
        raise ValueError(f"{name} must be > 0, got {value!r}")
    return result


def non_negative(name: str, value: float) -> float:
    """Return ``value`` as a float, or raise ``ValueError`` unless it is finite and >= 0.

    Parameters
    ----------
    name : str
        Argument name used in the error message.
    value : float
        Value to check.

    Returns
    -------
    float
        ``float(value)``.
    """
    result = finite(name, value)
    if result < 0.0:
        raise ValueError(f"{name} must be >= 0, got {value!r}")
    return result


def one_of(name: str, value: str, options: Collection[str]) -> str:
    """Return ``value`` if it is one of ``options``, else raise ``ValueError``.

    Parameters
    ----------
    name : str
        Argument name used in the error message.
    value : str
        Value to check.
    options : Collection[str]
        Accepted values.

    Returns
    -------
    str
        ``value`` unchanged.
    """
    if value not in options:
        raise ValueError(f"{name} must be one of {sorted(options)}, got {value!r}")
    return value
