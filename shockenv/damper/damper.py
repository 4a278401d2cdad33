"""``Damper``: a parameter set joined with a fidelity, ready for the solvers."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numba import njit

from .._jit import NJIT_UNCACHED
from .._nrt import borrowed
from . import model
from .params import DamperParams

_STATE_SCALES = {
    "full": np.array([1e6, 1e6, 1e-5, 1e-5, 1e5, 1e5, 1e-2, 5e-5]),
    "reduced": np.array([1e6, 1e6, 1e-2, 5e-5]),
}


@njit(**NJIT_UNCACHED)  # takes compiled functions as arguments: numba cannot cache those
def _eval_outputs(out_fn, states: np.ndarray, inputs: np.ndarray, p: np.ndarray, u: np.ndarray,
                  out: np.ndarray) -> None:
    # the rows skip numba's reference counts (_nrt.borrowed)
    states, inputs, p, u, out = borrowed(states), borrowed(inputs), borrowed(p), borrowed(u), borrowed(out)
    for k in range(states.shape[0]):
        out_fn(states[k], inputs[k], p, u[k], out[k])


@dataclass(frozen=True)
class Damper:
    """The monotube damper model at a given fidelity.

    Parameters
    ----------
    params
        The parameter set (SI units).
    fidelity
        ``"full"``: the thesis's 8 states (chamber pressures, port flows, valve pressures,
        floating-piston velocity, gas volume). ``"reduced"``: 4 states with the port-valve
        chains quasi-static (thesis Sect. 5.4).
    """

    params: DamperParams = field(default_factory=DamperParams)
    fidelity: model.Fidelity = "full"
    packed: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if self.fidelity not in ("full", "reduced"):
            raise ValueError(f"fidelity = {self.fidelity!r}: must be 'full' or 'reduced'")
        object.__setattr__(self, "packed", model.pack(self.params))

    @property
    def full(self) -> bool:
        return self.fidelity == "full"

    @property
    def mounted(self) -> bool:
        """Whether a mount bushing sits in series with the rod (``DamperParams.mount``): its
        deflection is then the last state and the kinematic input is the whole strut's."""
        return not self.params.mount.rigid

    @property
    def state_names(self) -> tuple[str, ...]:
        return model.state_names(self.params, self.fidelity)

    @property
    def state_units(self) -> tuple[str, ...]:
        return model.state_units(self.params, self.fidelity)

    @property
    def n_states(self) -> int:
        return len(self.state_names)

    @property
    def rhs(self):
        """The compiled right-hand side ``rhs(y, inp, p, u, f, jac, want_jac) -> status``."""
        if self.mounted:
            return model.full_mount_rhs if self.full else model.reduced_mount_rhs
        return model.full_rhs if self.full else model.reduced_rhs

    @property
    def project(self):
        """The compiled post-step constraint ``project(y_old, y_new)`` (check valves, stiction)."""
        return model.full_project if self.full else model.reduced_project

    @property
    def fp_index(self) -> int:
        """Index of the floating-piston velocity in the state vector."""
        return 6 if self.full else 2

    @property
    def gas_index(self) -> int:
        """Index of the gas volume in the state vector."""
        return model.GAS_INDEX[self.fidelity]

    @property
    def state_scales(self) -> np.ndarray:
        """Typical magnitudes of the states, for tolerances and finite differences. The mount's
        deflection counts at 200 N of force through it, as the chamber pressures' 2e5 Pa scale
        counts at ~200 N on the piston."""
        scales = _STATE_SCALES[self.fidelity].copy()
        if self.mounted:
            scales = np.append(scales, 200.0 / self.params.mount.stiffness_npm)
        return scales

    def damper_inputs(self, states: np.ndarray, inputs: np.ndarray) -> np.ndarray:
        """The damper's own kinematic input ``(x, v, a_tube)`` along a trajectory: the strut's
        input itself when rigid; behind a mount, the stroke and rate net of its deflection."""
        states = np.ascontiguousarray(np.atleast_2d(states), dtype=float)
        inputs = np.ascontiguousarray(np.atleast_2d(inputs), dtype=float)
        if not self.mounted:
            return inputs
        out = np.empty_like(inputs)
        model.damper_inputs(states, inputs, self.packed, out)
        return out

    def initial_state(self) -> np.ndarray:
        return model.initial_state(self.params, self.fidelity)

    def nominal_command(self) -> np.ndarray:
        return model.nominal_command(self.params)

    def derivative(self, y: np.ndarray, inp: np.ndarray, u: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """``(dy/dt, Jacobian)`` at one state, for inspection and tests."""
        n = self.n_states
        f, jac = np.zeros(n), np.zeros((n, n))
        u = self.nominal_command() if u is None else np.asarray(u, dtype=float)
        status = self.rhs(np.asarray(y, dtype=float), np.asarray(inp, dtype=float), self.packed, u, f, jac, True)
        if status != model.OK:
            raise ValueError(f"state {y} at input {inp} is outside the model (a chamber or gas volume <= 0)")
        return f, jac

    def outputs(self, states: np.ndarray, inputs: np.ndarray, u: np.ndarray | None = None) -> dict[str, np.ndarray]:
        """Every quantity of ``model.OUTPUTS`` along a trajectory (one row per sample); ``inputs``
        is the strut's motion (behind a mount the outputs are the damper's, at ``damper_inputs``)."""
        states = np.ascontiguousarray(np.atleast_2d(states), dtype=float)
        inputs = np.ascontiguousarray(np.atleast_2d(inputs), dtype=float)
        if self.mounted:
            inputs = self.damper_inputs(states, inputs)
        n = states.shape[0]
        u = self.nominal_command() if u is None else np.asarray(u, dtype=float)
        u = np.ascontiguousarray(np.broadcast_to(u, (n, 4)), dtype=float)
        out = np.zeros((n, model.N_OUTPUTS))
        fn = model.full_outputs if self.full else model.reduced_outputs
        _eval_outputs(fn, states, inputs, self.packed, u, out)
        return {name: out[:, i] for i, (name, _) in enumerate(model.OUTPUTS)}
