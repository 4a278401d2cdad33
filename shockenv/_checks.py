"""Argument checks shared by :mod:`shockenv.road` and :mod:`shockenv.metrics`.

Every error names the offending argument and its value, so a bad configuration or series is found
where it is written or passed, not several calls (or a NaN several reductions) later.

Scalar checks: :func:`finite`, :func:`positive`, :func:`non_negative`, :func:`one_of`.
Series checks: :func:`series`, :func:`flags`, :func:`same_length`, :func:`skip_samples`.
Fields of parameter dataclasses: :func:`plain_fields`, :func:`require`, :func:`fields_positive`,
:func:`fields_non_negative`, :func:`fields_in_range`.

NumPy scalars (``np.float32``, ``np.int64``, ``np.bool_``, ``np.str_``) are accepted wherever the
Python scalar is: the scalar checks take them as numbers, and :func:`plain_fields` turns the
fields of a parameter dataclass into the Python scalars (so equality, hashing, ``to_mapping`` and
YAML dumps see one type).
"""

from __future__ import annotations

import math
from collections.abc import Collection

import numpy as np
from numpy.typing import ArrayLike, NDArray

# Superset of the road and metrics copies: identical scalar checks plus the metrics series checks.
__all__ = [
    "fields_in_range",
    "fields_non_negative",
    "fields_positive",
    "finite",
    "flags",
    "non_negative",
    "one_of",
    "plain",
    "plain_fields",
    "positive",
    "require",
    "same_length",
    "series",
    "skip_samples",
]


def finite(name: str, value: float) -> float:
    """Return ``value`` as a float, or raise unless it is a finite real number.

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
    # bool is an int subclass; True as a length or a sample rate is always a mistake.
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise TypeError(f"{name} must be a real number, got {value!r}")
    result = float(value)
    if not math.isfinite(result):
        raise ValueError(f"{name} must be finite, got {value!r}")
    return result


def positive(name: str, value: float) -> float:
    """Return ``value`` as a float, or raise unless it is a finite real number > 0.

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
        If ``value`` is NaN, infinite or <= 0.
    """
    result = finite(name, value)
    if result <= 0.0:
        raise ValueError(f"{name} must be > 0, got {value!r}")
    return result


def non_negative(name: str, value: float) -> float:
    """Return ``value`` as a float, or raise unless it is a finite real number >= 0.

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
        If ``value`` is NaN, infinite or < 0.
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


def series(name: str, values: ArrayLike) -> NDArray[np.float64]:
    """Return ``values`` as a non-empty, finite, 1-D float64 array.

    Parameters
    ----------
    name : str
        Argument name used in the error message.
    values : array_like
        Uniformly sampled time series.

    Returns
    -------
    numpy.ndarray
        The series as float64 (a view when no conversion is needed).

    Raises
    ------
    ValueError
        If the series is not 1-D, is empty, is not numeric, or holds NaN or inf.
    """
    try:
        arr = np.asarray(values, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be a numeric 1-D array: {exc}") from exc
    if arr.ndim != 1:
        raise ValueError(f"{name} must be 1-D, got shape {arr.shape}")
    if arr.size == 0:
        raise ValueError(f"{name} is empty")
    bad = ~np.isfinite(arr)
    if bad.any():
        index = int(np.argmax(bad))
        raise ValueError(f"{name} contains a non-finite value ({arr[index]!r}) at index {index}")
    return arr


def flags(name: str, values: ArrayLike) -> NDArray[np.bool_]:
    """Return ``values`` as a non-empty 1-D boolean array.

    Parameters
    ----------
    name : str
        Argument name used in the error message.
    values : array_like
        Booleans, or numbers that are all exactly 0 or 1.

    Returns
    -------
    numpy.ndarray
        The flags as ``bool``.

    Raises
    ------
    ValueError
        If the series is not 1-D, is empty, or holds values other than 0/1 (NaN included).
    """
    arr = np.asarray(values)
    if arr.dtype != np.bool_:
        # A float series here is most likely a force or a pressure passed by mistake, so
        # anything but exact 0/1 is refused rather than thresholded.
        num = series(name, arr)
        if not np.all((num == 0.0) | (num == 1.0)):
            raise ValueError(f"{name} must be boolean (or only 0 and 1)")
        return num == 1.0
    if arr.ndim != 1:
        raise ValueError(f"{name} must be 1-D, got shape {arr.shape}")
    if arr.size == 0:
        raise ValueError(f"{name} is empty")
    return arr


def same_length(**arrays: NDArray[np.generic] | None) -> int:
    """Check that all given (non-``None``) series have the same number of samples.

    Parameters
    ----------
    **arrays : numpy.ndarray or None
        Series by argument name; ``None`` entries are skipped.

    Returns
    -------
    int
        The common length.

    Raises
    ------
    ValueError
        Naming the first series whose length differs from the first one given, or if none given.
    """
    ref_name: str | None = None
    ref_len = 0
    for name, arr in arrays.items():
        if arr is None:
            continue
        if ref_name is None:
            ref_name, ref_len = name, len(arr)
        elif len(arr) != ref_len:
            raise ValueError(
                f"{name} has {len(arr)} samples but {ref_name} has {ref_len}; "
                "all series must share one time base"
            )
    if ref_name is None:
        raise ValueError("no series given")
    return ref_len


def skip_samples(skip_s: float, fs_hz: float, n: int, *, name: str = "skip_s") -> int:
    """Number of leading samples covered by a settling time ``skip_s``.

    Parameters
    ----------
    skip_s : float
        Initial duration to leave out, s (>= 0).
    fs_hz : float
        Sample rate, Hz (already checked).
    n : int
        Record length, samples.
    name : str, optional
        Argument name used in error messages.

    Returns
    -------
    int
        ``round(skip_s * fs_hz)``, guaranteed < ``n``.

    Raises
    ------
    ValueError
        If ``skip_s`` is negative or not finite, or leaves no sample.
    """
    start = int(round(non_negative(name, skip_s) * float(fs_hz)))
    if start >= n:
        raise ValueError(f"{name} = {skip_s!r} s leaves no sample of the {n}-sample record")
    return start


# --- fields of frozen parameter dataclasses ---------------------------------------------------
# Their errors read "Class.field = value: must be ...", so a bad YAML value is found by its key.

def plain(value: object) -> object:
    """``value`` with NumPy scalars (also inside tuples and lists) turned into Python scalars."""
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, (tuple, list)) and any(isinstance(v, (np.generic, tuple, list)) for v in value):
        return type(value)(plain(v) for v in value)
    return value


def plain_fields(owner: object) -> None:
    """Replace NumPy scalar fields of the frozen dataclass ``owner`` by Python scalars, in place.

    Called first in ``__post_init__``, so ``np.float32(0.1)`` or ``np.int64(4)`` is accepted as a
    field value and stored as ``float``/``int`` (``np.bool_`` as ``bool``).
    """
    for name, value in vars(owner).items():
        converted = plain(value)
        if converted is not value:
            object.__setattr__(owner, name, converted)


def require(owner: object, name: str, ok: bool, what: str) -> None:
    """Raise ``ValueError`` naming ``owner``'s field ``name`` and its value unless ``ok``."""
    if not ok:
        raise ValueError(f"{type(owner).__name__}.{name} = {getattr(owner, name)!r}: must be {what}")


def _real(v: object) -> bool:
    return isinstance(v, (int, float, np.integer, np.floating)) and not isinstance(v, (bool, np.bool_)) \
        and math.isfinite(v)


def fields_positive(owner: object, *names: str) -> None:
    """Each named field is a finite real number > 0."""
    for n in names:
        v = getattr(owner, n)
        require(owner, n, _real(v) and v > 0, "finite and > 0")


def fields_non_negative(owner: object, *names: str) -> None:
    """Each named field is a finite real number >= 0."""
    for n in names:
        v = getattr(owner, n)
        require(owner, n, _real(v) and v >= 0, "finite and >= 0")


def fields_in_range(owner: object, low: float, high: float, *names: str, unit: str = "",
                    low_open: bool = False) -> None:
    """Each named field is a finite real number in ``[low, high]`` (``(low, high]`` if ``low_open``)."""
    lo_ok = (lambda v: v > low) if low_open else (lambda v: v >= low)
    what = f"{'(' if low_open else '['}{low:g}, {high:g}]{' ' + unit if unit else ''}"
    for n in names:
        v = getattr(owner, n)
        require(owner, n, _real(v) and lo_ok(v) and v <= high, f"finite and in {what}")
