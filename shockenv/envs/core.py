"""``SimCore``: N quarter cars with their roads, actuators, sensors and rewards.

The single environment is a core of one car, the vector environment a core of N; both step
through the same compiled kernel. Each car owns its ``numpy.random.Generator`` (passed in by
its environment), from which its roads, speeds and sensor noise are drawn at reset.
"""

from __future__ import annotations

import numpy as np

from .. import road as roads
from ..damper import model as dm
from ..metrics.iso2631 import wk_sos
from ..road.iso8608 import ISO8608_GD_N0, gd_n0
from ..scenario import Scenario  # the one scenario type, shared with the benchmark and training
from ..solvers import SolverError
from ..vehicle import quarter_car as qc
from . import kernel as kn
from .config import EnvConfig

# Observation scales: each quantity is divided by its scale (pressures after subtracting the
# gas charge pressure), so typical values are of order one.
PRESSURE_SCALE_PA = 1e6
VELOCITY_SCALE_MPS = 1.0
TRAVEL_SCALE_M = 0.1
BODY_ACC_SCALE_MPS2 = 10.0
WHEEL_ACC_SCALE_MPS2 = 100.0
ROAD_SCALE_M = 0.05
# RewardConfig.normalise_by: reference road of "road_intensity" (ISO 8608 class C at 20 m/s), and
# the floors of the passive means of "passive"
_REFERENCE_ROAD_INTENSITY = ISO8608_GD_N0["C"] * 20.0
_PASSIVE_FLOOR_ACC2 = 1e-6  # (m/s^2)^2
_PASSIVE_FLOOR_TYRE2 = 1e-6


def _obs_labels(config: EnvConfig) -> tuple[tuple[str, str, float], ...]:
    """(name, unit, scale) of every observation entry."""
    ob = config.observation
    if ob.mode == "full":
        rows = [("p_rod", "Pa", PRESSURE_SCALE_PA), ("p_head", "Pa", PRESSURE_SCALE_PA),
                ("p_gas", "Pa", PRESSURE_SCALE_PA), ("zdot_sprung", "m/s", VELOCITY_SCALE_MPS),
                ("zdot_unsprung", "m/s", VELOCITY_SCALE_MPS), ("stroke_rate", "m/s", VELOCITY_SCALE_MPS),
                ("stroke", "m", TRAVEL_SCALE_M), ("acc_sprung", "m/s2", BODY_ACC_SCALE_MPS2)]
        rows += [(f"valve_{lab}", "1", 1.0) for lab in config.action.labels]
    else:
        rows = [("acc_sprung", "m/s2", BODY_ACC_SCALE_MPS2), ("acc_unsprung", "m/s2", WHEEL_ACC_SCALE_MPS2),
                ("ride_height", "m", TRAVEL_SCALE_M)]
        if ob.sensor_pressures:
            rows += [("p_rod", "Pa", PRESSURE_SCALE_PA), ("p_head", "Pa", PRESSURE_SCALE_PA)]
    rows += [(f"road_ahead_{d:g}m", "m", ROAD_SCALE_M) for d in ob.preview_distances_m]
    return tuple(rows)


def command_map(config: EnvConfig) -> np.ndarray:
    """Rows (P_bo reb, P_bo comp, bleed reb, bleed comp): channel driving it, soft, firm, log, fixed."""
    a, d = config.action, config.damper
    m = np.zeros((4, 5))
    fixed = dm.nominal_command(d)
    for s in range(4):
        m[s, kn.M_CHAN] = -1.0
        m[s, kn.M_FIXED] = fixed[s]
    kinds = {"preload": ("blow_off",), "bleed": ("bleed",), "both": ("blow_off", "bleed")}[a.mode]
    for ki, kind in enumerate(kinds):
        for direction in (0, 1):  # rebound, compression
            chan = ki if a.channels == "shared" else direction * len(kinds) + ki
            slot = direction if kind == "blow_off" else 2 + direction
            lo, hi = a.blow_off_range_pa if kind == "blow_off" else a.bleed_area_range_m2
            m[slot] = (chan, lo, hi, 1.0 if kind == "bleed" else 0.0, fixed[slot])
    return m


class SimCore:
    """State and stepping of ``n`` cars under one configuration."""

    def __init__(self, config: EnvConfig, n: int) -> None:
        if not (isinstance(n, (int, np.integer)) and n >= 1):
            raise ValueError(f"num_envs = {n!r}: must be an integer >= 1")
        self.config = config
        self.n = int(n)
        self.full = config.fidelity == "full"
        self.h = config.physics_step_s
        self.n_sub = config.substeps
        self.p = qc.pack(config.vehicle, config.damper)
        self.y0 = qc.initial_state(config.damper, config.fidelity)
        self.n_states = self.y0.size
        self.cmd_map = command_map(config)
        self.n_act = config.action.size
        a = config.action
        self.act = np.array([a.time_constant_firming_s, a.time_constant_softening_s, a.rate_limit_per_s])
        fs = 1.0 / self.h
        self.sos = np.ascontiguousarray(wk_sos(fs))  # ISO 2631-1 Wk at the physics rate
        self.obs_labels = _obs_labels(config)
        self.n_obs = len(self.obs_labels)
        self.max_steps = config.max_episode_steps
        # road samples cover the episode plus one control step
        self.n_road = self.max_steps * self.n_sub + self.n_sub + 1
        n, ns = self.n, self.n_states
        self.ys = np.zeros((n, ns))
        self.ks = np.zeros(n, dtype=np.int64)
        self.roads = np.zeros((n, self.n_road, 2))
        self.targets = np.zeros((n, self.n_act))
        self.cs = np.zeros((n, self.n_act))
        self.wk_zs = np.zeros((n, self.sos.shape[0], 2))
        self.us = np.zeros((n, 4))
        self.fs, self.jacs, self.ws_ = np.zeros((n, ns)), np.zeros((n, ns, ns)), np.zeros((n, ns, ns))
        self.pivs = np.zeros((n, ns), dtype=np.int64)
        self.k1s, self.k2s, self.ytmps = np.zeros((n, ns)), np.zeros((n, ns)), np.zeros((n, ns))
        self.reports = np.zeros((n, kn.N_REPORT))
        self.status = np.zeros(n, dtype=np.int64)
        self.steps = np.zeros(n, dtype=np.int64)
        self.last_action = np.zeros((n, self.n_act))
        self.speeds = np.zeros(n)
        self.reward_gain = np.ones((n, 2))  # per car: factors on comfort, road holding (RewardConfig.normalise_by)
        self._shadow: SimCore | None = None  # one passive car for normalise_by = "passive"
        rc = config.reward
        self._needs_passive = rc.normalise_by == "passive" or rc.relative_to_passive
        # per car and step: the passive car's comfort and road-holding terms, gain applied
        # (RewardConfig.relative_to_passive; zero otherwise)
        self.passive_terms = np.zeros((n, self.max_steps if rc.relative_to_passive else 1, 2))
        self.profiles: list[roads.RoadProfile | None] = [None] * n
        self.scenarios: list[Scenario | None] = [None] * n
        ob = config.observation
        self.delay = ob.delay_steps if ob.mode == "sensors" else 0
        self.history = np.zeros((n, self.delay + 1, self.n_obs))
        self.noise = np.zeros((n, self.max_steps + 1, self.n_obs))
        self._noise_std = self._noise_scale()
        self._has_noise = bool(np.any(self._noise_std > 0))
        self._scales = np.array([s for _, _, s in self.obs_labels])
        self._preview = np.asarray(ob.preview_distances_m, dtype=float)
        self._obs_index, self._obs_offset, self._obs_scale = self._obs_layout()

    # --- layout -------------------------------------------------------------------------
    def _noise_scale(self) -> np.ndarray:
        ob = self.config.observation
        std = np.zeros(self.n_obs)
        if ob.mode == "sensors":
            for i, (name, _, _) in enumerate(self.obs_labels):
                if name.startswith("acc"):
                    std[i] = ob.accel_noise_std_mps2
                elif name == "ride_height":
                    std[i] = ob.height_noise_std_m
                elif name.startswith("p_"):
                    std[i] = ob.pressure_noise_std_pa
        return std

    def _obs_layout(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Report entries and offsets behind the state part of the observation."""
        source = {"p_rod": kn.R_PR, "p_head": kn.R_PH, "p_gas": kn.R_PG, "zdot_sprung": kn.R_VS,
                  "zdot_unsprung": kn.R_VU, "stroke_rate": kn.R_V, "stroke": kn.R_X, "acc_sprung": kn.R_AS,
                  "acc_unsprung": kn.R_AU, "ride_height": kn.R_X}
        p0 = self.config.damper.gas.pressure_pa
        idx, off, scale = [], [], []
        for name, _, s in self.obs_labels:
            if name in source:
                idx.append(source[name])
                off.append(p0 if name.startswith("p_") else 0.0)
                scale.append(1.0 / s)
        return np.array(idx, dtype=np.int64), np.array(off), np.array(scale)

    # --- reset --------------------------------------------------------------------------
    def draw_scenario(self, rng: np.random.Generator, options: dict | None) -> Scenario:
        """The episode's road: from ``options`` where given, else drawn from the road config."""
        rc = self.config.road
        options = dict(options or {})
        if "scenario" in options:
            sc = options.pop("scenario")
            if not isinstance(sc, Scenario):
                raise TypeError(f"options['scenario'] must be a Scenario, got {type(sc).__name__}")
            if options:
                raise ValueError(f"unknown reset options {sorted(options)} besides 'scenario'")
            return sc
        allowed = {"road_class", "speed_mps", "road_seed", "road_profile"}
        unknown = set(options) - allowed
        if unknown:
            raise ValueError(f"unknown reset option(s) {sorted(unknown)}; allowed: {sorted(allowed | {'scenario'})}")
        weights = np.asarray(rc.class_weights, dtype=float)
        road_class = options.get("road_class")
        if road_class is None and options.get("road_profile") is None:
            road_class = rc.classes[int(rng.choice(len(rc.classes), p=weights / weights.sum()))]
        speed = options.get("speed_mps")
        if speed is None:
            speed = float(rng.uniform(*rc.speed_range_mps))
        if not (np.isfinite(speed) and speed > 0):
            raise ValueError(f"options['speed_mps'] = {speed!r}: must be finite and > 0")
        profile = options.get("road_profile")
        if profile is not None and not isinstance(profile, roads.RoadProfile):
            raise TypeError(f"options['road_profile'] must be a RoadProfile, got {type(profile).__name__}")
        return Scenario(speed_mps=float(speed), road_class=road_class, road_seed=options.get("road_seed"),
                        profile=profile)

    def _road_profile(self, sc: Scenario, rng: np.random.Generator) -> roads.RoadProfile:
        if sc.profile is not None:
            return sc.profile
        if sc.road_class is None:
            raise ValueError("a Scenario needs a road_class or a profile")
        rc = self.config.road
        duration = self.n_road * self.h
        length = sc.speed_mps * duration + float(self._preview.max(initial=0.0)) + 1.0
        gen = np.random.default_rng(sc.road_seed) if sc.road_seed is not None else rng
        dx = 0.05
        n_max = min(rc.n_max_cycles_per_m, 0.5 / dx)
        profile = roads.generate_iso8608(gen, sc.road_class, length, dx, n_min=rc.n_min_cycles_per_m, n_max=n_max)
        if rc.events_per_km > 0:  # drawn after the road from the same generator: fixed by road_seed too
            profile = roads.scatter_events(gen, profile, rc.events_per_km)
        return profile

    def reset_car(self, i: int, rng: np.random.Generator, options: dict | None = None) -> None:
        sc = self.draw_scenario(rng, options)
        profile = self._road_profile(sc, rng)
        profile = profile.translated(height_m=-float(profile.height(0.0)))  # start from static equilibrium
        t = np.arange(self.n_road) * self.h
        xs = sc.speed_mps * t
        self.roads[i, :, 0] = profile.height(xs)
        self.roads[i, :, 1] = sc.speed_mps * profile.slope(xs)
        self.profiles[i] = profile
        self.scenarios[i] = sc
        self.speeds[i] = sc.speed_mps
        self.ys[i] = self.y0
        self.ks[i] = 0
        self.steps[i] = 0
        self.wk_zs[i] = 0.0
        nominal = self.nominal_normalised()
        self.cs[i] = nominal
        self.targets[i] = nominal
        self.last_action[i] = 2.0 * nominal - 1.0
        std = self._noise_std
        if self._has_noise:
            self.noise[i] = rng.standard_normal((self.max_steps + 1, self.n_obs)) * std
        self._initial_report(i)
        obs = self._state_obs(i)
        self.history[i] = obs
        series = self.passive_series(i) if self._needs_passive else None
        self.reward_gain[i] = self._reward_gain(sc, series)
        if self.config.reward.relative_to_passive:
            rc = self.config.reward
            self.passive_terms[i, :, 0] = self.reward_gain[i, 0] * series[:, 0] / rc.comfort_scale_mps2 ** 2
            self.passive_terms[i, :, 1] = self.reward_gain[i, 1] * series[:, 1]

    def _reward_gain(self, sc: Scenario, series: np.ndarray | None) -> tuple[float, float]:
        """Factors on a car's comfort and road-holding terms (RewardConfig.normalise_by)."""
        how = self.config.reward.normalise_by
        if how == "road_intensity" and sc.profile is None and sc.road_class is not None:
            g = _REFERENCE_ROAD_INTENSITY / (gd_n0(sc.road_class) * sc.speed_mps)
            return g, g
        if how == "passive":
            acc2, tyre2 = series.mean(axis=0)
            return (self.config.reward.comfort_scale_mps2 ** 2 / max(acc2, _PASSIVE_FLOOR_ACC2),
                    1.0 / max(tyre2, _PASSIVE_FLOOR_TYRE2))
        return 1.0, 1.0

    def passive_series(self, i: int) -> np.ndarray:
        """Per control step (rows), the comfort mean square (Wk-weighted or not, as the reward)
        and the squared relative tyre load of the passive damper on car ``i``'s road from rest."""
        if self._shadow is None:
            self._shadow = SimCore(self.config, 1)
        sh = self._shadow
        sh.roads[0] = self.roads[i]
        sh.ys[0], sh.ks[0], sh.wk_zs[0] = self.y0, 0, 0.0
        sh.cs[0] = sh.targets[0] = self.nominal_normalised()
        key = kn.R_AW2 if self.config.reward.comfort_weighting == "wk" else kn.R_AS2
        active = np.ones(1, dtype=bool)
        out = np.empty((self.max_steps, 2))
        for k in range(self.max_steps):
            sh._advance_physics(active, whose=f" (the passive reference of car {i})")
            out[k, 0] = sh.reports[0, key]
            out[k, 1] = sh.reports[0, kn.R_TYRE2]
        return out

    def nominal_normalised(self) -> np.ndarray:
        """Normalised actuator position (0 soft, 1 firm) of the damper's own valve setting."""
        c = np.zeros(self.n_act)
        nominal = dm.nominal_command(self.config.damper)
        for s in range(4):
            ch = int(self.cmd_map[s, kn.M_CHAN])
            if ch < 0:
                continue
            lo, hi = self.cmd_map[s, kn.M_LO], self.cmd_map[s, kn.M_HI]
            if self.cmd_map[s, kn.M_LOG] > 0:
                c[ch] = np.log(nominal[s] / lo) / np.log(hi / lo)
            else:
                c[ch] = (nominal[s] - lo) / (hi - lo)
        return np.clip(c, 0.0, 1.0)

    def _initial_report(self, i: int) -> None:
        r = self.reports[i]
        r[:] = 0.0
        d = self.config.damper
        r[kn.R_PR] = r[kn.R_PH] = r[kn.R_PG] = r[kn.R_PEAK_P] = d.gas.pressure_pa
        r[kn.R_FD] = qc.static_damper_force(d)
        r[kn.R_FT] = self.config.vehicle.static_tyre_force_n
        u = np.zeros(4)
        kn._command(self.cs[i], self.cmd_map, u)
        r[kn.R_U0:kn.R_U3 + 1] = u

    # --- step ---------------------------------------------------------------------------
    def set_actions(self, actions: np.ndarray, active: np.ndarray | None = None) -> None:
        """Hold new valve targets (normalised 0 soft .. 1 firm) from actions in [-1, 1]."""
        if active is None:
            np.multiply(actions + 1.0, 0.5, out=self.targets)
        else:
            self.targets[active] = 0.5 * (actions[active] + 1.0)

    def advance(self, active: np.ndarray) -> None:
        """One control step of every active car (the batch in parallel over the cores)."""
        self._advance_physics(active)
        self.steps += active
        if self.n == 1:
            if self.delay:
                self.history[0, :-1] = self.history[0, 1:]
            self.history[0, -1] = self._state_obs(0)
        else:
            idx = np.flatnonzero(active)
            if self.delay:
                self.history[idx, :-1] = self.history[idx, 1:]
            self.history[idx, -1] = self._state_obs_batch(idx)

    def _advance_physics(self, active: np.ndarray, whose: str = "") -> None:
        """The compiled control step of the active cars alone (no observations, no rewards); a
        failure raises ``SolverError`` with the time and the named state (``whose`` says whose car)."""
        fn = kn.advance_batch if self.n > 1 else kn.advance_serial
        fn(self.full, active, self.ys, self.ks, self.n_sub, self.h, self.roads, self.p, self.targets, self.cs,
           self.act, self.cmd_map, self.sos, self.wk_zs, self.us, self.fs, self.jacs, self.ws_, self.pivs, self.k1s,
           self.k2s, self.ytmps, self.reports, self.status)
        if self.status.any():
            bad = np.flatnonzero(active & (self.status != 0))
            if bad.size:
                i = int(bad[0])
                t = (self.ks[i] + self.n_sub) * self.h
                names = ("z_s", "zdot_s", "z_u", "zdot_u") + (dm.FULL_STATES if self.full else dm.REDUCED_STATES)
                raise SolverError(f"car {i}{whose}: physics failure (status {int(self.status[i])})", t, self.ys[i],
                                  names)
        self.ks += self.n_sub * active

    # --- observations, rewards, info ----------------------------------------------------
    def _state_obs(self, i: int) -> np.ndarray:
        # the single env's hot path: same arithmetic as _state_obs_batch without its indexing,
        # which would cost ~15 % of a step
        r = self.reports[i]
        obs = np.empty(self.n_obs)
        m = self._obs_index.size
        obs[:m] = (r[self._obs_index] - self._obs_offset) * self._obs_scale
        k = m
        if self.config.observation.mode == "full":
            obs[k:k + self.n_act] = 2.0 * self.cs[i] - 1.0
            k += self.n_act
        if self._preview.size:  # road ahead relative to the road under the tyre
            x = self.speeds[i] * self.ks[i] * self.h
            obs[k:] = (self.profiles[i].height(x + self._preview) - r[kn.R_ZR]) / ROAD_SCALE_M
        if self._has_noise:
            obs += self.noise[i, min(int(self.steps[i]), self.max_steps)] / self._scales
        return obs

    def _state_obs_batch(self, idx: np.ndarray) -> np.ndarray:
        """``_state_obs`` for the cars ``idx`` at once (the same arithmetic, row by row)."""
        r = self.reports[idx]
        obs = np.empty((idx.size, self.n_obs))
        m = self._obs_index.size
        obs[:, :m] = (r[:, self._obs_index] - self._obs_offset) * self._obs_scale
        k = m
        if self.config.observation.mode == "full":
            obs[:, k:k + self.n_act] = 2.0 * self.cs[idx] - 1.0
            k += self.n_act
        if self._preview.size:
            for row, i in enumerate(idx):
                x = self.speeds[i] * self.ks[i] * self.h
                obs[row, k:] = (self.profiles[i].height(x + self._preview) - r[row, kn.R_ZR]) / ROAD_SCALE_M
        if self._has_noise:
            obs += self.noise[idx, np.minimum(self.steps[idx], self.max_steps)] / self._scales
        return obs

    def reward_terms_batch(self, idx: np.ndarray, actions: np.ndarray) -> dict[str, np.ndarray]:
        """``reward_terms`` of the cars ``idx`` as arrays."""
        r, rc = self.reports[idx], self.config.reward
        da = actions[idx] - self.last_action[idx]
        g = self.reward_gain[idx]
        ref = self.passive_terms[idx, np.minimum(self.steps[idx], self.passive_terms.shape[1]) - 1]
        return {
            "comfort": g[:, 0] * r[:, kn.R_AW2 if rc.comfort_weighting == "wk" else kn.R_AS2] / rc.comfort_scale_mps2 ** 2
            - ref[:, 0],
            "road_holding": g[:, 1] * r[:, kn.R_TYRE2] - ref[:, 1],
            "travel": r[:, kn.R_BUMP2] / rc.travel_scale_m ** 2,
            "action_rate": np.einsum("ij,ij->i", da, da),
        }

    def observation(self, i: int) -> np.ndarray:
        return self.history[i, 0].astype(np.float32)

    def reward_terms(self, i: int, action: np.ndarray) -> dict[str, float]:
        # scalar twin of reward_terms_batch for the single env's hot path
        r, rc = self.reports[i], self.config.reward
        da = action - self.last_action[i]
        g = self.reward_gain[i]
        ref = self.passive_terms[i, min(int(self.steps[i]), self.passive_terms.shape[1]) - 1]
        return {
            "comfort": float(g[0] * r[kn.R_AW2 if rc.comfort_weighting == "wk" else kn.R_AS2] / rc.comfort_scale_mps2 ** 2
                             - ref[0]),
            "road_holding": float(g[1] * r[kn.R_TYRE2] - ref[1]),
            "travel": float(r[kn.R_BUMP2] / rc.travel_scale_m ** 2),
            "action_rate": float(np.dot(da, da)),
        }

    def reward(self, terms: dict[str, float]) -> float:
        w = self.config.reward.weights
        return -float(sum(w[k] * v for k, v in terms.items()))

    def info(self, i: int, terms: dict[str, float] | None = None) -> dict:
        r = self.reports[i]
        info = {
            "time_s": float(self.ks[i] * self.h),
            "damper_force_n": float(r[kn.R_FD]),
            "p_rod_pa": float(r[kn.R_PR]),
            "p_head_pa": float(r[kn.R_PH]),
            "p_gas_pa": float(r[kn.R_PG]),
            "valve_command": {"blow_off_rebound_pa": float(r[kn.R_U0]), "blow_off_compression_pa": float(r[kn.R_U1]),
                              "bleed_area_rebound_m2": float(r[kn.R_U2]),
                              "bleed_area_compression_m2": float(r[kn.R_U3])},
            "valve_position": self.cs[i].copy(),
            "blowoff_open": (bool(r[kn.R_BO_R]), bool(r[kn.R_BO_C])),
            "tyre_force_n": float(r[kn.R_FT]),
            "travel_m": float(r[kn.R_X]),
            "acc_sprung_mps2": float(r[kn.R_AS]),
            "acc_unsprung_mps2": float(r[kn.R_AU]),
            # sums over the step's physics substeps, for exact episode metrics
            "wk_acc_sq_mean_m2ps4": float(r[kn.R_AW2]),
            "wk_acc_4th_mean_m4ps8": float(r[kn.R_AW4]),
            "wk_acc_peak_mps2": float(r[kn.R_AWPEAK]),
            "acc_sq_mean_m2ps4": float(r[kn.R_AS2]),
            "tyre_load_rel_sq_mean": float(r[kn.R_TYRE2]),
            "damper_work_j": float(r[kn.R_EDISS]),
            "peak_pressure_pa": float(r[kn.R_PEAK_P]),
            "cavitation": bool(r[kn.R_ANY_CAV]),
            "bump_stop": bool(r[kn.R_ANY_BUMP]),
            "lift_off": bool(r[kn.R_ANY_LIFT]),
            "road_height_m": float(r[kn.R_ZR]),
            "speed_mps": float(self.speeds[i]),
        }
        if terms is not None:
            info["reward_terms"] = terms
        return info
