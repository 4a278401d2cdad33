"""Dyno records: CSV files with a column mapping, units and sign conventions, checked.

Rigs differ (docs/references.md, dyno records): columns are named as each rig's software
likes, units are mm, kN, lbf ..., and sign conventions vary between rigs and even between the
files of one campaign. A :class:`RecordFormat` names the columns and says how to turn them
into the rig convention of this package (docs/model.md, sign conventions):

* stroke ``x`` from mid-stroke, **positive in extension** (rebound), stroke rate ``v = dx/dt``;
* rig force **positive in tension** (the damper pulls on the rig, Eq. 2.173).

:func:`check_signs` then checks the result physically: a damper dissipates, so force and
stroke rate must correlate positively; and a gas-charged monotube pushes its rod out, so the
force at the turning points (zero speed) is a compression (negative). The first is an error,
the second a warning (a tare can hide it).
"""

from __future__ import annotations

import csv
import math
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal

import numpy as np

__all__ = ["ColumnMap", "Record", "RecordFormat", "RecordError", "SignWarning", "check_signs", "read_record",
           "write_record"]

_TIME = {"s": 1.0, "ms": 1e-3}
_LENGTH = {"m": 1.0, "mm": 1e-3, "in": 0.0254}
_SPEED = {"m/s": 1.0, "mm/s": 1e-3, "in/s": 0.0254}
_FORCE = {"N": 1.0, "kN": 1e3, "lbf": 4.4482216152605, "kgf": 9.80665}
_TEMPERATURE_OFFSET = {"degC": 0.0, "K": -273.15}


class RecordError(ValueError):
    """A record that cannot be used: the message names the file and the key or column."""


class SignWarning(UserWarning):
    """A record whose gas-force offset has the sign a gas-charged monotube cannot give."""


@dataclass(frozen=True)
class ColumnMap:
    """CSV column names (the header text, exactly). Give ``displacement`` or ``velocity``."""

    time: str = "time"
    force: str = "force"
    displacement: str | None = "displacement"
    velocity: str | None = None
    temperature: str | None = None
    segment: str | None = None

    def __post_init__(self) -> None:
        if self.displacement is None and self.velocity is None:
            raise ValueError("ColumnMap: give displacement or velocity (both null)")
        for name in ("time", "force"):
            if not (isinstance(getattr(self, name), str) and getattr(self, name)):
                raise ValueError(f"ColumnMap.{name} = {getattr(self, name)!r}: must be a column name")


@dataclass(frozen=True)
class RecordFormat:
    """How one rig writes its CSV files."""

    columns: ColumnMap = field(default_factory=ColumnMap)
    time_unit: Literal["s", "ms"] = "s"
    displacement_unit: Literal["m", "mm", "in"] = "m"
    velocity_unit: Literal["m/s", "mm/s", "in/s"] = "m/s"
    force_unit: Literal["N", "kN", "lbf", "kgf"] = "N"
    temperature_unit: Literal["degC", "K"] = "degC"
    force_positive: Literal["tension", "compression"] = "tension"
    displacement_positive: Literal["extension", "compression"] = "extension"
    #: the rig's displacement reading at the damper's mid-stroke (in the file's unit and sign);
    #: subtracted, so that x = 0 is mid-stroke as in the model
    displacement_zero: float = 0.0
    delimiter: str = ","

    def __post_init__(self) -> None:
        for name, allowed in (("time_unit", _TIME), ("displacement_unit", _LENGTH), ("velocity_unit", _SPEED),
                              ("force_unit", _FORCE), ("temperature_unit", _TEMPERATURE_OFFSET)):
            if getattr(self, name) not in allowed:
                raise ValueError(f"RecordFormat.{name} = {getattr(self, name)!r}: must be one of {sorted(allowed)}")
        if self.force_positive not in ("tension", "compression"):
            raise ValueError(f"RecordFormat.force_positive = {self.force_positive!r}: must be 'tension' or "
                             f"'compression'")
        if self.displacement_positive not in ("extension", "compression"):
            raise ValueError(f"RecordFormat.displacement_positive = {self.displacement_positive!r}: must be "
                             f"'extension' or 'compression'")
        if not math.isfinite(self.displacement_zero):
            raise ValueError(f"RecordFormat.displacement_zero = {self.displacement_zero!r}: must be finite")
        if len(self.delimiter) != 1:
            raise ValueError(f"RecordFormat.delimiter = {self.delimiter!r}: must be one character")


@dataclass(frozen=True)
class Record:
    """One dyno record in SI units and the rig convention (x, v > 0 extension; force > 0 tension)."""

    name: str
    t_s: np.ndarray
    force_n: np.ndarray
    x_m: np.ndarray | None = None
    v_mps: np.ndarray | None = None
    temperature_c: np.ndarray | None = None
    segment: np.ndarray | None = None
    source: str = ""

    @property
    def sample_rate_hz(self) -> float:
        return float(1.0 / np.median(np.diff(self.t_s)))


def _column(rows: list[list[str]], header: list[str], name: str, path: Path, key: str) -> np.ndarray:
    if name not in header:
        raise RecordError(f"{path}: columns.{key} = {name!r}: no such column; the header has {header}")
    i = header.index(name)
    out = np.empty(len(rows))
    for k, row in enumerate(rows):
        try:
            out[k] = float(row[i])
        except (ValueError, IndexError):
            raise RecordError(f"{path}: line {k + 2}, column {name!r} (columns.{key}): "
                              f"{row[i] if i < len(row) else '<missing>'!r} is not a number") from None
    if not np.all(np.isfinite(out)):
        k = int(np.flatnonzero(~np.isfinite(out))[0])
        raise RecordError(f"{path}: line {k + 2}, column {name!r} (columns.{key}): not finite")
    return out


def read_record(path: str | Path, fmt: RecordFormat | None = None, name: str | None = None,
                need_force: bool = True) -> Record:
    """Read a dyno CSV (one header line) into a :class:`Record` in SI units and the rig convention
    (``need_force=False``: a motion alone, the force column may be absent)."""
    fmt = RecordFormat() if fmt is None else fmt
    path = Path(path)
    try:
        with path.open(newline="", encoding="utf-8-sig") as fh:
            lines = [row for row in csv.reader(fh, delimiter=fmt.delimiter) if row and any(c.strip() for c in row)]
    except OSError as exc:
        raise RecordError(f"{path}: cannot be read ({exc.strerror})") from None
    if len(lines) < 3:
        raise RecordError(f"{path}: needs a header line and at least two rows, has {len(lines)} line(s)")
    header = [h.strip() for h in lines[0]]
    rows = lines[1:]
    cols = fmt.columns
    t = _column(rows, header, cols.time, path, "time") * _TIME[fmt.time_unit]
    if np.any(np.diff(t) <= 0):
        k = int(np.flatnonzero(np.diff(t) <= 0)[0])
        raise RecordError(f"{path}: column {cols.time!r} (columns.time) must increase strictly; "
                          f"line {k + 3} has {t[k + 1]!r} s after {t[k]!r} s")
    if need_force or cols.force in header:
        force = _column(rows, header, cols.force, path, "force") * _FORCE[fmt.force_unit]
    else:
        force = np.full(t.size, np.nan)
    if fmt.force_positive == "compression":
        force = -force
    sign = 1.0 if fmt.displacement_positive == "extension" else -1.0
    x = v = temp = seg = None
    if cols.displacement is not None:
        raw = _column(rows, header, cols.displacement, path, "displacement")
        x = sign * (raw - fmt.displacement_zero) * _LENGTH[fmt.displacement_unit]
    if cols.velocity is not None:
        v = sign * _column(rows, header, cols.velocity, path, "velocity") * _SPEED[fmt.velocity_unit]
    if cols.temperature is not None:
        temp = _column(rows, header, cols.temperature, path, "temperature") + _TEMPERATURE_OFFSET[fmt.temperature_unit]
    if cols.segment is not None:
        seg = _column(rows, header, cols.segment, path, "segment")
    return Record(name or path.stem, t, force, x, v, temp, seg, str(path))


def write_record(path: str | Path, t_s: np.ndarray, x_m: np.ndarray, force_n: np.ndarray,
                 temperature_c: np.ndarray | None = None) -> Path:
    """Write a record in this package's own format (``time [s], displacement [m], force [N]``,
    rig convention), through a temporary file (``shockenv._output``)."""
    from .. import _output

    path = Path(path)
    cols = [np.asarray(t_s, float), np.asarray(x_m, float), np.asarray(force_n, float)]
    header = ["time", "displacement", "force"]
    if temperature_c is not None:
        cols.append(np.asarray(temperature_c, float))
        header.append("temperature")
    data = np.column_stack(cols)
    with _output.replace_files([path], "record") as (tmp,), tmp.open("w", newline="") as fh:
        writer = csv.writer(fh)
        writer.writerow(header)
        writer.writerows(np.char.mod("%.9g", data).tolist())
    return path


def check_signs(name: str, v_mps: np.ndarray, force_n: np.ndarray, *, turning_fraction: float = 0.05) -> float:
    """Check a record's signs in the rig convention; return its zero-speed force offset [N].

    Raises :class:`RecordError` when force and stroke rate correlate negatively (a damper
    dissipates: with tension and extension positive, ``corr(F, v) > 0``); the likely cause is a
    wrong ``force_positive`` or ``displacement_positive``. Warns (:class:`SignWarning`) when the
    mean force at the turning points (``|v|`` below ``turning_fraction`` of its peak) is a
    tension: a gas-charged monotube pushes its rod out, ``F_rig = -(P_g - P_atm) A_rod`` at
    rest (Eq. 2.173), unless the rig tared the gas force away.
    """
    v = np.asarray(v_mps, float)
    f = np.asarray(force_n, float)
    if np.std(v) == 0 or np.std(f) == 0:
        raise RecordError(f"record {name!r}: stroke rate or force is constant; nothing to fit")
    corr = float(np.corrcoef(v, f)[0, 1])
    if corr <= 0:
        raise RecordError(f"record {name!r}: force and stroke rate correlate negatively (r = {corr:.2f}); in the "
                          f"rig convention (force > 0 in tension, displacement > 0 in extension) a damper "
                          f"dissipates, r > 0: check format.force_positive and format.displacement_positive")
    slow = np.abs(v) <= turning_fraction * np.max(np.abs(v))
    offset = float(np.mean(f[slow])) if slow.any() else float(np.mean(f))
    if offset > 0:
        warnings.warn(f"record {name!r}: the force at zero speed is a tension ({offset:+.1f} N); a gas-charged "
                      f"monotube pushes its rod out (compression at rest, Eq. 2.173): a wrong force sign, or a "
                      f"rig tare that removed the gas force (the fit's tare absorbs an offset)", SignWarning,
                      stacklevel=2)
    return offset
