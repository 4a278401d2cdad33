"""The fit spec: a YAML file mapped strictly onto frozen dataclasses.

Example (``shockenv/configs/fit/example/spec.yaml`` ships one)::

    name: my_damper_fitted          # name of the fitted parameter set
    base: thesis_monotube           # a named damper set, or a YAML path relative to this file
    fixed: ["gas.pressure_pa=20e5"] # known facts, dotted key=value as --set
    fidelity: reduced
    format: {columns: {time: t, displacement: x_mm, force: F}, displacement_unit: mm}
    records:
      - file: slow.csv
      - {file: fast.csv, force_positive: compression}  # this file's convention differs
    parameters:
      - {key: rebound_valve.blow_off_pressure_pa, bounds: [5.0e4, 1.0e6], transform: log}
    solver: {starts: 2, loss: soft_l1, workers: 2}

Unknown keys and wrong types are errors naming the dotted key (``shockenv.config``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

from ..config import ConfigError, apply_overrides, from_mapping, load_config, load_yaml_file
from ..damper.params import DamperParams
from .io import RecordFormat

__all__ = ["FitSpec", "ParameterSpec", "RecordSpec", "SolverSpec", "load_spec"]


@dataclass(frozen=True)
class ParameterSpec:
    """One fitted physical parameter: a dotted key of ``DamperParams``, its bounds and transform."""

    key: str
    bounds: tuple[float, float]
    transform: Literal["log", "linear"] = "log"
    initial: float | None = None  # default: the base set's value (clipped into the bounds)

    def __post_init__(self) -> None:
        lo, hi = self.bounds
        if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
            raise ValueError(f"ParameterSpec.bounds = {self.bounds!r} (key {self.key}): must be (low, high), "
                             f"finite, low < high")
        if self.transform not in ("log", "linear"):
            raise ValueError(f"ParameterSpec.transform = {self.transform!r} (key {self.key}): must be 'log' or "
                             f"'linear'")
        if self.transform == "log" and lo <= 0:
            raise ValueError(f"ParameterSpec.bounds = {self.bounds!r} (key {self.key}): a log transform needs "
                             f"low > 0")
        if self.initial is not None and not lo <= self.initial <= hi:
            raise ValueError(f"ParameterSpec.initial = {self.initial!r} (key {self.key}): must lie in the bounds "
                             f"{self.bounds!r}")


@dataclass(frozen=True)
class RecordSpec:
    """One record: its file (relative to the spec), the conventions in which it differs from the
    shared ``FitSpec.format`` (files of one campaign do), and preprocessing options."""

    file: str
    name: str | None = None
    force_positive: Literal["tension", "compression"] | None = None  # default: FitSpec.format's
    displacement_positive: Literal["extension", "compression"] | None = None
    displacement_zero: float | None = None
    cutoff_hz: float | None = None  # low-pass of the displacement; default 12 x the stroke frequency
    max_cycles: int | None = None
    weight: float = 1.0
    temperature_c: float | None = None  # oil temperature of this record (needs the Walther law, see FitSpec)

    def __post_init__(self) -> None:
        if self.cutoff_hz is not None and not (math.isfinite(self.cutoff_hz) and self.cutoff_hz > 0):
            raise ValueError(f"RecordSpec.cutoff_hz = {self.cutoff_hz!r} ({self.file}): must be > 0")
        if self.max_cycles is not None and self.max_cycles < 1:
            raise ValueError(f"RecordSpec.max_cycles = {self.max_cycles!r} ({self.file}): must be >= 1")
        if not (math.isfinite(self.weight) and self.weight > 0):
            raise ValueError(f"RecordSpec.weight = {self.weight!r} ({self.file}): must be > 0")


@dataclass(frozen=True)
class SolverSpec:
    """Multi-start robust least squares (``scipy.optimize.least_squares``)."""

    starts: int = 2  # the first from the initial values, the others drawn in the bounds
    loss: Literal["linear", "soft_l1", "huber", "cauchy", "arctan"] = "soft_l1"
    f_scale: float = 3.0  # residual scale of the robust loss, in units of each record's noise
    diff_step: float = 1e-3  # relative finite-difference step in the transformed parameters
    max_nfev: int = 40
    workers: int = 2  # processes for the simulations (records x Jacobian columns)
    seed: int = 0
    start_spread: float = 0.5  # other starts: uniform in this fraction of the (transformed) bounds, centred

    def __post_init__(self) -> None:
        if not (isinstance(self.starts, int) and self.starts >= 1):
            raise ValueError(f"SolverSpec.starts = {self.starts!r}: must be an integer >= 1")
        if self.loss not in ("linear", "soft_l1", "huber", "cauchy", "arctan"):
            raise ValueError(f"SolverSpec.loss = {self.loss!r}: must be linear, soft_l1, huber, cauchy or arctan")
        for name in ("f_scale", "diff_step"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"SolverSpec.{name} = {value!r}: must be finite and > 0")
        if not (isinstance(self.max_nfev, int) and self.max_nfev >= 1):
            raise ValueError(f"SolverSpec.max_nfev = {self.max_nfev!r}: must be an integer >= 1")
        if not (isinstance(self.workers, int) and self.workers >= 1):
            raise ValueError(f"SolverSpec.workers = {self.workers!r}: must be an integer >= 1")
        if not 0 < self.start_spread <= 1:
            raise ValueError(f"SolverSpec.start_spread = {self.start_spread!r}: must be in (0, 1]")


@dataclass(frozen=True)
class FitSpec:
    """What to fit to which records."""

    records: tuple[RecordSpec, ...]
    parameters: tuple[ParameterSpec, ...]
    name: str = "fitted"
    base: str = "thesis_monotube"
    fixed: tuple[str, ...] = ()
    fidelity: Literal["full", "reduced"] = "reduced"
    dt_s: float = 2e-4
    solver_mode: Literal["fixed", "adaptive"] = "fixed"  # fast solver: fixed steps keep the force smooth
    format: RecordFormat = field(default_factory=RecordFormat)
    tare: bool = True  # a per-record force offset (nuisance parameter)
    #: run each record's model at its oil temperature (fluid.temperature_c, Walther law): its
    #: RecordSpec.temperature_c, else the mean of its temperature column
    temperature_from_records: bool = False
    warmup_cycles: float = 0.5  # cycles at the start of each record left out of the residual: the
    # model starts at rest, the damper on the rig in the middle of its hysteresis
    solver: SolverSpec = field(default_factory=SolverSpec)
    directory: str = ""  # where the spec lives (set by load_spec; files are relative to it)

    def __post_init__(self) -> None:
        if not self.records:
            raise ValueError("FitSpec.records: give at least one record")
        if not self.parameters:
            raise ValueError("FitSpec.parameters: give at least one parameter")
        keys = [p.key for p in self.parameters]
        dup = sorted({k for k in keys if keys.count(k) > 1})
        if dup:
            raise ValueError(f"FitSpec.parameters: key(s) {dup} given twice")
        if self.fidelity not in ("full", "reduced"):
            raise ValueError(f"FitSpec.fidelity = {self.fidelity!r}: must be 'full' or 'reduced'")
        if not (math.isfinite(self.dt_s) and 1e-6 <= self.dt_s <= 1e-3):
            raise ValueError(f"FitSpec.dt_s = {self.dt_s!r}: must be in [1e-6, 1e-3] s")
        if self.solver_mode not in ("fixed", "adaptive"):
            raise ValueError(f"FitSpec.solver_mode = {self.solver_mode!r}: must be 'fixed' or 'adaptive'")
        if self.solver_mode == "fixed" and self.dt_s > 2.5e-4:
            raise ValueError(f"FitSpec.dt_s = {self.dt_s!r}: fixed steps must be at most 2.5e-4 s")
        if any(r.temperature_c is not None for r in self.records) and not self.temperature_from_records:
            raise ValueError("FitSpec.records[].temperature_c is given: set temperature_from_records: true")
        if not (math.isfinite(self.warmup_cycles) and self.warmup_cycles >= 0):
            raise ValueError(f"FitSpec.warmup_cycles = {self.warmup_cycles!r}: must be >= 0")

    def path(self, file: str) -> Path:
        p = Path(file)
        return p if p.is_absolute() else Path(self.directory) / p

    def base_params(self) -> DamperParams:
        """The base set with the fixed facts applied (errors name the key)."""
        from ..resources import config_file

        base = Path(self.base)
        if base.suffix in (".yaml", ".yml"):
            path = self.path(self.base)
        else:
            try:
                path = config_file("damper", self.base)
            except (FileNotFoundError, ValueError) as exc:
                raise ConfigError(f"base = {self.base!r}: {exc}") from None
        params = load_config(DamperParams, path)
        if self.fixed:
            params = apply_overrides(params, list(self.fixed))
        for p in self.parameters:  # every key must exist and be a number
            value: Any = params
            for part in p.key.split("."):
                if not hasattr(value, part):
                    raise ConfigError(f"parameters: key {p.key!r}: {part!r} is not a field of "
                                      f"{type(value).__name__}")
                value = getattr(value, part)
            if not isinstance(value, float):
                raise ConfigError(f"parameters: key {p.key!r} is {value!r}, not a real-valued parameter")
        return params

    def record_format(self, rec: RecordSpec) -> RecordFormat:
        """The shared format with this record's own conventions."""
        from dataclasses import replace

        changes = {k: getattr(rec, k) for k in ("force_positive", "displacement_positive", "displacement_zero")
                   if getattr(rec, k) is not None}
        return replace(self.format, **changes)


def load_spec(path: str | Path) -> FitSpec:
    """Load a fit spec YAML (strict: unknown keys and wrong types raise ``ConfigError``)."""
    path = Path(path)
    data = load_yaml_file(path)
    if not isinstance(data, dict):
        raise ConfigError(f"{path}: the top level must be a mapping")
    data = dict(data)
    if "directory" in data:
        raise ConfigError(f"{path}: 'directory' is set by the loader, not a spec key")
    data["directory"] = str(path.resolve().parent)
    try:
        return from_mapping(FitSpec, data)
    except ConfigError as exc:
        raise ConfigError(f"{path}: {exc}") from None
