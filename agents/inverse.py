"""Inverse damper map: which valve firmness gives the force a semi-active law asks for.

Semi-active laws ask for a force; the damper is commanded through its valves. ``ForceMap``
builds the quasi-steady damping force ``F(v, s)`` of the damper model itself
(``shockenv.damper.characteristic.steady_force``) on a grid of stroke rates ``v`` and
firmness ``s`` (0 softest .. 1 firmest: every action entry at ``2 s - 1``), and inverts it
by interpolation along ``s``, where it is monotone. A force the damper cannot give is
replaced by the nearest one it can: a semi-active damper only dissipates, so a force of
the wrong sign, or one beyond the firmest setting, gets the softest or firmest valve.
Maps are cached per parameter set and action configuration, and rebuilt when they change.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from shockenv.damper.characteristic import steady_force
from shockenv.damper.params import DamperParams
from shockenv.envs import kernel as kn
from shockenv.envs.config import EnvConfig
from shockenv.envs.core import command_map

SPEEDS_MPS = np.concatenate([np.linspace(0.0, 0.2, 21)[1:], np.linspace(0.25, 1.0, 16), [1.5, 2.5]])
FIRMNESS = np.linspace(0.0, 1.0, 21)
MIN_SPEED_MPS = 1e-4


class ForceMap:
    """``F(v, s)``: damping force magnitude [N] (gas force excluded) vs stroke speed and firmness."""

    def __init__(self, damper: DamperParams, config: EnvConfig) -> None:
        cmd_map = command_map(config)
        n_act = config.action.size
        self.speeds = SPEEDS_MPS
        self.firmness = FIRMNESS
        self.rebound = np.zeros((FIRMNESS.size, SPEEDS_MPS.size))
        self.compression = np.zeros_like(self.rebound)
        u = np.zeros(4)
        for j, s in enumerate(FIRMNESS):
            kn._command(np.full(n_act, s), cmd_map, u)
            self.rebound[j] = steady_force(damper, SPEEDS_MPS, u, include_gas=False)
            self.compression[j] = -steady_force(damper, -SPEEDS_MPS, u, include_gas=False)

        grid = np.concatenate([[0.0], self.speeds])
        self._grid = grid
        self._tables = (np.hstack([np.zeros((FIRMNESS.size, 1)), self.rebound]),
                        np.hstack([np.zeros((FIRMNESS.size, 1)), self.compression]))

    def _column(self, v_mps: float) -> np.ndarray:
        """Force magnitude at stroke rate ``v`` for every firmness of the grid."""
        table = self._tables[0] if v_mps >= 0 else self._tables[1]
        speed = min(abs(v_mps), self._grid[-1])
        i = min(int(np.searchsorted(self._grid, speed, side="right")) - 1, self._grid.size - 2)
        w = (speed - self._grid[i]) / (self._grid[i + 1] - self._grid[i])
        return table[:, i] * (1.0 - w) + table[:, i + 1] * w

    def force(self, v_mps: float, s: float) -> float:
        """Damping force magnitude at stroke rate ``v`` and firmness ``s`` (bilinear)."""
        return float(np.interp(s, self.firmness, self._column(v_mps)))

    def firmness_for(self, v_mps: float, force_n: float) -> float:
        """Firmness in [0, 1] whose damping force magnitude at ``v`` is nearest ``force_n`` (>= 0)."""
        if force_n <= 0.0 or abs(v_mps) < MIN_SPEED_MPS:
            return 0.0  # nothing asked, or the piston (nearly) still: any setting gives ~no force
        col = self._column(v_mps)  # increasing in firmness
        return float(np.clip(np.interp(force_n, col, self.firmness), 0.0, 1.0))


@lru_cache(maxsize=16)
def force_map(damper: DamperParams, config: EnvConfig) -> ForceMap:
    """The cached map of a (hashable, frozen) parameter set and configuration."""
    return ForceMap(damper, config)


def firmness_action(s: float, size: int) -> np.ndarray:
    """Action with every entry at firmness ``s`` (0 soft .. 1 firm)."""
    return np.full(size, 2.0 * float(np.clip(s, 0.0, 1.0)) - 1.0, dtype=np.float32)
