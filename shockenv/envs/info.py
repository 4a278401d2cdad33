"""The ``info`` of MonoShock-v0: one flat layout for reset and step, single and vector env.

Every entry is a scalar (Python ``float``, ``bool`` or, for the solver's counts, ``int`` in the
single env) except ``valve_position`` (float64, one entry per action entry) and
``failure_reason`` (``str``); the vector env holds the same keys as arrays with the cars along
the first axis (``object`` for ``failure_reason``, as Gymnasium's SyncVectorEnv makes of
strings), each with its Gymnasium ``_key`` mask. The reward terms are ``reward_<term>`` (zero
after a reset: no step has been taken). Every float is finite (the health guard,
``shockenv.envs.core``).

| key | unit | meaning |
|---|---|---|
| ``time_s`` | s | time since the episode's start |
| ``damper_force_n``, ``tyre_force_n`` | N | at the end of the step |
| ``p_rod_pa``, ``p_head_pa``, ``p_gas_pa`` | Pa | chamber and gas pressures |
| ``valve_command_<slot>`` | Pa, m^2 | blow-off pressures and bleed areas sent to the valves |
| ``valve_position`` | 1 | actuator positions, 0 soft .. 1 firm |
| ``blowoff_open_rebound``, ``blowoff_open_compression`` | bool | a blow-off valve opened in the step |
| ``travel_m``, ``road_height_m``, ``speed_mps`` | m, m, m/s | stroke, road under the tyre, speed |
| ``acc_sprung_mps2``, ``acc_unsprung_mps2`` | m/s^2 | step-mean accelerations |
| ``wk_acc_*``, ``acc_sq_mean_m2ps4``, ``tyre_load_rel_sq_mean`` | | sums over the step's substeps |
| ``damper_work_j``, ``peak_pressure_pa`` | J, Pa | over the step |
| ``cavitation``, ``bump_stop``, ``lift_off`` | bool | happened in the step |
| ``solver_steps``, ``solver_rejected_steps`` | 1 (int) | the physics' ROS2 steps in the step, accepted, rejected |
| ``solver_factorisations`` | 1 (int) | iteration matrices factorised (fewer than the trials with Jacobian reuse) |
| ``solver_steps_at_minimum`` | 1 (int) | steps of the smallest size (1e-9 s) taken over the tolerance (0 but at tight tolerances) |
| ``reward_comfort``, ``reward_road_holding``, ``reward_travel``, ``reward_action_rate`` | 1 | the reward terms |
| ``car_sprung_mass_kg``, ``car_tyre_stiffness_npm``, ``car_gas_pressure_pa`` | kg, N/m, Pa | the episode's car (``EnvConfig.randomisation`` or a pinned ``Scenario.car``; the configured car otherwise) |
| ``car_entrained_air_fraction``, ``car_valve_wear``, ``car_static_tyre_force_n`` | 1, 1, N | its damper's air, valve wear factor, static tyre load |
| ``oil_temperature_c`` | degC | oil temperature at the end of the step (only with ``damper.thermal`` on) |
| ``physics_failure`` | bool | the car's physics failed in this step (vector envs; the single env raises) |
| ``failure_reason`` | str | what failed ("stroke limit: ...", "step rejected: ...", "numerical blow-up: ...", "validity bound: ..."), "" if none |

A failed car's other entries are those of its last good step, its reward terms zero.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from . import kernel as kn
from .cars import CAR_KEYS
from .reward import TERMS

if TYPE_CHECKING:
    from .core import SimCore

#: float entries read from the report row
REPORT_FLOATS = {
    "damper_force_n": kn.R_FD, "p_rod_pa": kn.R_PR, "p_head_pa": kn.R_PH, "p_gas_pa": kn.R_PG,
    "valve_command_blow_off_rebound_pa": kn.R_U0, "valve_command_blow_off_compression_pa": kn.R_U1,
    "valve_command_bleed_area_rebound_m2": kn.R_U2, "valve_command_bleed_area_compression_m2": kn.R_U3,
    "tyre_force_n": kn.R_FT, "travel_m": kn.R_X, "acc_sprung_mps2": kn.R_AS, "acc_unsprung_mps2": kn.R_AU,
    # sums over the step's physics substeps, for exact episode metrics
    "wk_acc_sq_mean_m2ps4": kn.R_AW2, "wk_acc_4th_mean_m4ps8": kn.R_AW4, "wk_acc_peak_mps2": kn.R_AWPEAK,
    "acc_sq_mean_m2ps4": kn.R_AS2, "tyre_load_rel_sq_mean": kn.R_TYRE2, "damper_work_j": kn.R_EDISS,
    "peak_pressure_pa": kn.R_PEAK_P, "road_height_m": kn.R_ZR,
}
#: bool entries read from the report row (set when > 0)
REPORT_FLAGS = {"blowoff_open_rebound": kn.R_BO_R, "blowoff_open_compression": kn.R_BO_C,
                "cavitation": kn.R_ANY_CAV, "bump_stop": kn.R_ANY_BUMP, "lift_off": kn.R_ANY_LIFT}
#: int entries read from the report row (the solver's work in the step)
REPORT_COUNTS = {"solver_steps": kn.R_N_STEPS, "solver_rejected_steps": kn.R_N_REJECTED,
                 "solver_factorisations": kn.R_N_FACTORS, "solver_steps_at_minimum": kn.R_N_AT_MIN}
REWARD_KEYS = tuple(f"reward_{t}" for t in TERMS)
FAILURE_KEYS = ("physics_failure", "failure_reason")
#: every info key, in order
KEYS = ("time_s", *REPORT_FLOATS, "valve_position", *REPORT_FLAGS, *REPORT_COUNTS, "speed_mps", *REWARD_KEYS,
        *CAR_KEYS, *FAILURE_KEYS)


def car_info(core: SimCore, i: int) -> dict[str, Any]:
    """The info of car ``i``: Python scalars, the ``valve_position`` array and the
    ``failure_reason`` string, gathered from the report row in one pass."""
    info = _info(float(core.ks[i]) * core.h, core.reports[i].tolist(), core.cs[i].copy(), float(core.speeds[i]),
                 core.reward_model.terms[i].tolist(), core.car_values[i].tolist(), bool(core.failed[i]),
                 core.failure_reasons[i])
    temps = getattr(core, "oil_temperatures_c", None)  # DamperParams.thermal on (shockenv.damper.thermal)
    if temps is not None:
        info["oil_temperature_c"] = float(temps[i])
    return info


def car_infos(core: SimCore) -> list[dict[str, Any]]:
    """``[car_info(core, i) for every car]``, each array read once for all cars (the SB3 VecEnv's
    list of infos)."""
    temps = getattr(core, "oil_temperatures_c", None)
    infos = [_info(float(k) * core.h, row, c, speed, terms, car, failed, reason) for k, row, c, speed, terms, car,
             failed, reason in zip(core.ks.tolist(), core.reports.tolist(), core.cs.copy(), core.speeds.tolist(),
                                   core.reward_model.terms.tolist(), core.car_values.tolist(), core.failed.tolist(),
                                   core.failure_reasons)]
    if temps is not None:
        for info, t in zip(infos, temps.tolist()):
            info["oil_temperature_c"] = t
    return infos


def _info_builder():
    """``_info(time_s, row, valves, speed, terms, car, failed, reason)``: one car's info from its
    report row (a list) and its other values, in the order of ``KEYS``.

    Generated from the tables above as one function that copies a dict already holding every
    key and stores each value under its constant key (``row[R_FD]``, ``row[R_BO_R] > 0.0``, ...).
    That takes 1.5 us against 3.5 us for ``dict(zip(KEYS, values))``, which also builds the
    value tuple and grows the dict's table as it fills (measured for the single env's step,
    whose whole Python part is ~20 us)."""
    stores = ["time_s"] + [f"row[{col}]" for col in REPORT_FLOATS.values()] + ["valves"]
    stores += [f"row[{col}] > 0.0" for col in REPORT_FLAGS.values()]
    stores += [f"int(row[{col}])" for col in REPORT_COUNTS.values()] + ["speed"]
    stores += [f"terms[{j}]" for j in range(len(REWARD_KEYS))] + [f"car[{j}]" for j in range(len(CAR_KEYS))]
    stores += ["failed", "reason"]
    assert len(stores) == len(KEYS)
    body = "\n".join(f"    info[{key!r}] = {value}" for key, value in zip(KEYS, stores))
    source = (f"def _info(time_s, row, valves, speed, terms, car, failed, reason):\n    info = _EMPTY.copy()\n"
              f"{body}\n    return info\n")
    namespace = {"_EMPTY": dict.fromkeys(KEYS)}
    exec(compile(source, f"<{__name__}._info>", "exec"), namespace)
    return namespace["_info"]


_info = _info_builder()


def batch_info(core: SimCore, mask: np.ndarray) -> dict[str, Any]:
    """The infos of all cars as arrays (cars along the first axis), each with its ``_key``
    mask ``mask`` (Gymnasium's vector convention: the cars whose entry is set)."""
    r = core.reports
    values: dict[str, np.ndarray] = {"time_s": core.ks * core.h}
    for key, col in REPORT_FLOATS.items():
        values[key] = r[:, col].copy()
    values["valve_position"] = core.cs.copy()
    for key, col in REPORT_FLAGS.items():
        values[key] = r[:, col] > 0
    for key, col in REPORT_COUNTS.items():
        values[key] = r[:, col].astype(np.int64)
    values["speed_mps"] = core.speeds.copy()
    for j, key in enumerate(REWARD_KEYS):
        values[key] = core.reward_model.terms[:, j].copy()
    for j, key in enumerate(CAR_KEYS):
        values[key] = core.car_values[:, j].copy()
    values["physics_failure"] = core.failed.copy()
    reasons = np.empty(core.n, dtype=object)
    reasons[:] = core.failure_reasons
    values["failure_reason"] = reasons
    keys = KEYS
    temps = getattr(core, "oil_temperatures_c", None)  # DamperParams.thermal on (shockenv.damper.thermal)
    if temps is not None:
        values["oil_temperature_c"] = np.array(temps, dtype=float)
        keys = KEYS + ("oil_temperature_c",)
    infos: dict[str, Any] = {}
    for key in keys:
        infos[key], infos["_" + key] = values[key], mask.copy()
    return infos
