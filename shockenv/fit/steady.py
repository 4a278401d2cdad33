"""Fit valve parameters to a tabulated steady force-velocity curve (a damper's data sheet).

Dampers are specified by their steady characteristic: force at a few constant stroke rates
per direction. ``fit_steady_table`` adjusts chosen parameters (dotted keys as in ``--set``)
so that ``shockenv.damper.characteristic.steady_force`` matches such a table in relative
terms, by ``scipy.optimize.least_squares`` in log-parameters from several starting points.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares

from ..config import ConfigError, apply_overrides
from ..damper.characteristic import steady_force
from ..damper.params import DamperParams


@dataclass(frozen=True)
class SteadyFit:
    params: DamperParams
    values: dict[str, float]
    speeds_mps: np.ndarray
    target_n: np.ndarray
    model_n: np.ndarray

    @property
    def relative_error(self) -> np.ndarray:
        return self.model_n / self.target_n - 1.0


def _get(obj: object, key: str) -> float:
    for part in key.split("."):
        obj = getattr(obj, part)
    return float(obj)  # type: ignore[arg-type]


def steady_table_force(params: DamperParams, speeds_mps: np.ndarray, include_gas: bool = False) -> np.ndarray:
    """Steady force at the stroke rates ``speeds_mps`` (signed: > 0 rebound) [N]."""
    return steady_force(params, np.asarray(speeds_mps, dtype=float), include_gas=include_gas)


def fit_steady_table(base: DamperParams, speeds_mps: Sequence[float], forces_n: Sequence[float],
                     bounds: Mapping[str, tuple[float, float]], *, include_gas: bool = False,
                     starts: int = 4, seed: int = 0) -> SteadyFit:
    """Fit the parameters named in ``bounds`` (dotted keys, positive, fitted in log) to the table.

    ``speeds_mps`` are signed stroke rates (rebound > 0), ``forces_n`` the rig forces there
    (tension > 0). ``include_gas=False`` compares the damping force alone (data sheets give
    the force with the gas force subtracted). Returns the best of ``starts`` starts.
    """
    v = np.asarray(speeds_mps, dtype=float)
    target = np.asarray(forces_n, dtype=float)
    if v.shape != target.shape or v.ndim != 1 or v.size == 0:
        raise ValueError(f"speeds_mps and forces_n must be 1-D of equal length, got {v.shape} and {target.shape}")
    if np.any(np.sign(v) != np.sign(target)):
        raise ValueError("forces_n must have the sign of speeds_mps (rebound tension > 0, compression < 0)")
    keys = list(bounds)
    for k in keys:
        lo, hi = bounds[k]
        if not (0 < lo < hi):
            raise ValueError(f"bounds[{k!r}] = {bounds[k]!r}: must be (low, high) with 0 < low < high")
        _get(base, k)  # the key must exist
    lo = np.log([bounds[k][0] for k in keys])
    hi = np.log([bounds[k][1] for k in keys])

    def make(z: np.ndarray) -> DamperParams:
        return apply_overrides(base, {k: float(np.exp(zi)) for k, zi in zip(keys, z)})

    def residual(z: np.ndarray) -> np.ndarray:
        try:
            p = make(z)
        except (ConfigError, ValueError):
            return np.full(v.size, 10.0)
        return steady_table_force(p, v, include_gas) / target - 1.0

    rng = np.random.default_rng(seed)
    best = None
    for i in range(starts):
        z0 = np.clip(np.log([_get(base, k) for k in keys]), lo, hi) if i == 0 else rng.uniform(lo, hi)
        r = least_squares(residual, z0, bounds=(lo, hi), diff_step=1e-4, x_scale=1.0)
        if best is None or r.cost < best.cost:
            best = r
    assert best is not None
    params = make(best.x)
    return SteadyFit(params, {k: float(np.exp(z)) for k, z in zip(keys, best.x)}, v, target,
                     steady_table_force(params, v, include_gas))
