"""``SimCore``: the thin stepping core of N quarter cars, shared by the single and the vector env.

The single environment is a core of one car, the vector environment (and its SB3 form) a core
of N; all of them reset through ``reset_car`` and step through ``step``, the one control step
(actions in, rewards and truncations out) behind every front-end. The core owns the physical
state and steps it through the compiled kernel; it composes

* a ``ScenarioSource`` (shockenv.envs.scenario): each episode's road and speed,
* an ``ObservationModel`` (shockenv.envs.observation): scaling, sensor noise, delay, preview,
* a ``RewardModel`` (shockenv.envs.reward): the named reward terms and their weighted sum,

and ``shockenv.envs.info`` builds the flat ``info`` from its state. Each car owns its
``numpy.random.Generator`` (passed in by its environment), from which its roads, speeds and
sensor noise are drawn at reset.

Health guard (issue 11): after every control step the kernel checks each car
(``kernel.car_health``, in the same compiled call as the physics): a solver failure, a non-finite state or report, a chamber or the gas
at zero volume, a pressure above the model's validity bound (0.1 x the oil's bulk modulus), or
the chambers' oil changed by more than ``kernel.OIL_STEP_LIMIT_M3`` in the step (solver error)
is a physics failure, and no value of such a step reaches an observation, reward or info. With
``failures="raise"`` (the single env) it raises ``SolverError`` naming the reason, the time and
the state; with ``failures="flag"`` (the vector envs) the car's state, report and counters stay
as they were before the step, ``failed[i]`` and ``failure_reasons[i]`` say what happened, and
``step`` truncates the car (reward 0); the other cars step on untouched and in sync.
"""

from __future__ import annotations

import threading
from collections.abc import Mapping

import numpy as np

from .. import road as roads
from ..damper import model as dm
from ..damper import thermal
from ..metrics.iso2631 import wk_sos
from ..solvers import SolverError
from ..solvers import fast as fast_solver
from ..vehicle import quarter_car as qc
from . import arena, cars
from . import info as info_
from . import kernel as kn
from . import stepper
from .config import EnvConfig
from .observation import Cars, ObservationModel
from .reward import RewardModel
from .scenario import Scenario, ScenarioSource

__all__ = ["PASSIVE_REDRAWS", "Scenario", "SimCore", "command_map"]

#: how often ``SimCore.reset_car`` draws a road again when the passive reference fails on it
PASSIVE_REDRAWS = 3


def command_map(config: EnvConfig) -> np.ndarray:
    """Rows (P_bo reb, P_bo comp, bleed reb, bleed comp): channel driving it, soft, firm, log, fixed.

    Soft and firm are ``ActionConfig``'s absolute ranges, or when the ranges resolve to relative
    (``EnvConfig.resolved_action_ranges``) its scale ranges times each direction's own valve
    setting (``nominal_command``)."""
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
            if config.resolved_action_ranges == "relative":  # scales of this direction's own valve
                scale = a.blow_off_scale_range if kind == "blow_off" else a.bleed_scale_range
                lo, hi = scale[0] * fixed[slot], scale[1] * fixed[slot]
            m[slot] = (chan, lo, hi, 1.0 if kind == "bleed" else 0.0, fixed[slot])
    return m


#: numba's workqueue threading layer (shockenv's choice where tbb is missing, see shockenv/__init__.py)
#: aborts if two threads launch parallel code at once: shockenv's parallel launches take turns
_PARALLEL_LOCK = threading.Lock()


def _advance_batch_locked(*args) -> int:
    with _PARALLEL_LOCK:
        return kn.advance_batch(*args)


def cars_of(active: np.ndarray) -> Cars:
    """The cars ``active`` marks: a slice when it marks all (cheaper indexing, same arithmetic)."""
    return slice(None) if active.all() else np.flatnonzero(active)


class SimCore:
    """State and stepping of ``n`` cars under one configuration."""

    def __init__(self, config: EnvConfig, n: int, failures: str = "raise") -> None:
        if not (isinstance(n, (int, np.integer)) and n >= 1):
            raise ValueError(f"num_envs = {n!r}: must be an integer >= 1")
        if failures not in ("raise", "flag"):
            raise ValueError(f"failures = {failures!r}: must be 'raise' or 'flag'")
        self.failures = failures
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
        self.sos = np.ascontiguousarray(wk_sos(1.0 / self.h))  # ISO 2631-1 Wk at the physics rate
        self.max_steps = config.max_episode_steps
        self.observation_model = ObservationModel(config, self.n)
        self.reward_model = RewardModel(config, self.n)
        # road samples cover the episode plus one control step
        self.n_road = self.max_steps * self.n_sub + self.n_sub + 1
        lookahead_m = float(self.observation_model.preview_m.max(initial=0.0))
        self.scenario_source = ScenarioSource(config, self.n_road, lookahead_m)
        n, ns = self.n, self.n_states
        # per car: packed parameters, command map and rest state, the configured car's unless a
        # reset gives a car its own (the kernel reads row i for car i)
        self.ps = np.tile(self.p, (n, 1))
        self.cmd_maps = np.tile(self.cmd_map, (n, 1, 1))
        self.y0s = np.tile(self.y0, (n, 1))
        self.ys = self.y0s.copy()  # every car at rest until its first reset
        self._all_ids = np.arange(n)
        # per car: its configuration when a reset gave it a car of its own (None: the configured
        # car), and the values info reports of it (shockenv.envs.info.CAR_KEYS)
        self.car_configs: list[EnvConfig | None] = [None] * n
        self.car_values = np.tile(cars.car_values(config, None), (n, 1))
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
        self.solver_tol = kn.solver_tolerances(config)  # error control (or fixed steps), issue 11
        self.inps = np.zeros((n, kn.SCRATCH_ROWS, kn.SCRATCH_WIDTH))  # per-car solver scratch (advance_one)
        self.status = np.zeros(n, dtype=np.int64)
        self.failed = np.zeros(n, dtype=bool)  # physics failure in the car's last step (failures="flag")
        # oil temperature per car (DamperParams.thermal; shockenv.damper.thermal), None when off
        self.oil_temperatures_c = (np.full(n, config.damper.fluid.temperature_c)
                                   if config.damper.thermal.enabled else None)
        self.failure_reasons = [""] * n
        if failures == "flag":  # the state before the step, restored on the cars that fail
            self._saved = (np.empty_like(self.ys), np.empty_like(self.cs), np.empty_like(self.wk_zs),
                           np.empty_like(self.reports))
        self.steps = np.zeros(n, dtype=np.int64)
        self.last_action = np.zeros((n, self.n_act))
        self.speeds = np.zeros(n)
        self.profiles: list[roads.RoadProfile | None] = [None] * n
        self.scenarios: list[Scenario | None] = [None] * n
        self._shadow: SimCore | None = None  # one passive car for the reward's passive reference
        # the whole control step as one compiled call (shockenv.envs.stepper) unless the observation
        # needs Python between the physics and its rows (the preview's road profiles, the filters)
        self._compiled_step = not self.observation_model.needs_python
        self._pack_arrays()

    def _packed_owners(self) -> dict[str, object]:
        """The objects that ``stepper.PACKED`` names as owners of its arrays."""
        return {"core": self, "obs": self.observation_model, "reward": self.reward_model}

    def packed_arrays(self) -> list[np.ndarray]:
        """The control step's arrays, in the order of ``stepper.PACKED`` (after construction:
        views of the buffers in ``_packed``)."""
        owners = self._packed_owners()
        return [getattr(owners[o], name) for o, name in stepper.PACKED]

    def _pack_arrays(self) -> None:
        """Move the control step's arrays (``stepper.PACKED``) into two buffers
        (``shockenv.envs.arena``): the attributes become views of them, and the compiled step
        takes the buffers instead of 34 arrays. Called at construction and after unpickling
        (a pickled view is an array of its own)."""
        self._packed, views = arena.pack(self.packed_arrays())
        owners = self._packed_owners()
        for (o, name), view in zip(stepper.PACKED, views):
            setattr(owners[o], name, view)
        # the Python path's kernel arguments after (full, active), in their order: bound once (the
        # arrays are only ever changed in place), so a step passes one tuple instead of 24 lookups
        self._kernel_arrays = (self.ys, self.ks, self.n_sub, self.h, self.roads, self.ps, self.targets, self.cs,
                               self.act, self.cmd_maps, self.sos, self.wk_zs, self.us, self.fs, self.jacs, self.ws_,
                               self.pivs, self.k1s, self.k2s, self.ytmps, self.reports, self.status, self.solver_tol,
                               self.inps)
        om, rm = self.observation_model, self.reward_model
        self._step_args = (*self._packed.args, self.n_sub, self.h, om._valves, om.has_noise, *rm._consts)

    def __getstate__(self) -> dict:
        state = self.__dict__.copy()
        for derived in ("_packed", "_kernel_arrays", "_step_args"):
            del state[derived]
        return state

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state)
        self._pack_arrays()

    # --- views of the composed models -----------------------------------------------------
    @property
    def obs_labels(self) -> tuple[tuple[str, str, float], ...]:
        return self.observation_model.labels

    @property
    def n_obs(self) -> int:
        return self.observation_model.size

    @property
    def history(self) -> np.ndarray:
        """Each car's observation delay line (row 0 is what its agent sees now)."""
        return self.observation_model.history

    @property
    def reward_gain(self) -> np.ndarray:
        """Per car: the factors on its comfort and road-holding terms (RewardConfig.normalise_by)."""
        return self.reward_model.gain

    # --- reset --------------------------------------------------------------------------
    def draw_scenario(self, rng: np.random.Generator, options: dict | None) -> Scenario:
        """The episode's scenario from ``options`` and ``rng`` (see ``ScenarioSource.draw``)."""
        return self.scenario_source.draw(rng, options)

    def reset_car(self, i: int, rng: np.random.Generator, options: dict | None = None) -> None:
        """Start a new episode of car ``i``: road from ``options`` and ``rng``, then its sensor
        noise, then its car: pinned by ``options['car']`` or the scenario's ``car``, else drawn
        from ``config.randomisation`` if set, else the configured car (``shockenv.envs.cars``).

        When the reward needs the passive damper's run on the episode's road and the physics
        fails on it (an extreme drawn road or car the passive valves cannot ride), a road drawn
        from ``rng`` is drawn again, all of it (road, noise, car), up to
        :data:`PASSIVE_REDRAWS` times: a training run's autoreset does not die on one bad draw,
        and the same seed still gives the same episodes. A road the caller fixed (a scenario
        with its profile or road seed, ``road_seed``, ``road_profile``) is never replaced: its
        failure raises ``SolverError``, as does the last redraw's."""
        for attempt in range(PASSIVE_REDRAWS + 1):
            sc = self._start_episode(i, rng, options)
            if not self.reward_model.needs_passive:
                self.reward_model.start(i, sc, None)
                return
            try:
                passive = self.passive_series(i)
            except SolverError as exc:
                drawn = self.scenario_source.draws_road(sc)
                if not drawn or attempt == PASSIVE_REDRAWS:
                    tried = f" after {attempt} redraw(s) of the road" if drawn else " (its road is fixed)"
                    raise SolverError(f"{exc.reason}{tried}", exc.t, exc.state, exc.names) from exc
                continue
            self.reward_model.start(i, sc, passive)
            return

    def _start_episode(self, i: int, rng: np.random.Generator, options: dict | None) -> Scenario:
        """Car ``i`` at rest at the start of a new road and car (``reset_car``), its reward not started."""
        options, pinned, where = self._car_option(options)
        car_cfg = None if pinned is None else cars.car_config(self.config, pinned, where)  # before any change
        road = self.scenario_source.sample(rng, options)
        sc = road.scenario
        self.observation_model.draw_noise(i, rng)
        car = pinned
        if car is None and self.config.randomisation.enabled:  # drawn after road and noise
            car = cars.draw_variant(self.config.randomisation, rng)
            car_cfg = cars.car_config(self.config, car, "the randomised car")
        self._set_car(i, car, car_cfg)
        if self.oil_temperatures_c is not None:  # the oil starts cold again, its row's viscosity too
            thermal.reset_env_temperature(self.oil_temperatures_c, i, (car_cfg or self.config).damper,
                                          self.ps[i, qc.N_VEHICLE:])
        self.roads[i] = road.samples
        self.profiles[i] = road.profile
        self.scenarios[i] = sc
        self.speeds[i] = sc.speed_mps
        self.ys[i] = self.y0s[i]
        self.ks[i] = 0
        self.steps[i] = 0
        self.wk_zs[i] = 0.0
        self.failed[i] = False
        self.failure_reasons[i] = ""
        nominal = self.nominal_normalised(i)
        self.cs[i] = nominal
        self.targets[i] = nominal
        self.last_action[i] = 2.0 * nominal - 1.0
        self._initial_report(i)
        self.observation_model.start(i, self._measure(np.array([i]))[0], sc.speed_mps)
        return sc

    @staticmethod
    def _car_option(options: dict | None):
        """(road options, pinned car or None, its name for errors): ``options['car']`` taken out
        (the scenario source knows roads only), or the car of ``options['scenario']``."""
        if not options or not isinstance(options, Mapping):  # not a mapping: the scenario source says so
            return options, None, ""
        if "car" in options:
            rest = {k: v for k, v in options.items() if k != "car"}
            if "scenario" in rest:
                raise ValueError("reset options ['car']: not allowed besides 'scenario' (give the scenario its car)")
            from .config import check_car_option

            return rest, check_car_option("options['car']", options["car"]), "options['car']"
        sc = options.get("scenario")
        car = getattr(sc, "car", None)
        return options, car, "options['scenario'].car"

    def _set_car(self, i: int, car, car_cfg: EnvConfig | None) -> None:
        """Car ``i``'s packed parameters, command map, rest state and info values: those of
        ``car_cfg`` (the configured car changed by ``car``), or of the configured car if None."""
        if car_cfg is None:
            if self.car_configs[i] is None:
                return  # the rows hold the configured car already
            self.ps[i], self.cmd_maps[i], self.y0s[i] = self.p, self.cmd_map, self.y0
        else:
            self.ps[i] = qc.pack(car_cfg.vehicle, car_cfg.damper)
            self.cmd_maps[i] = command_map(car_cfg)
            self.y0s[i] = qc.initial_state(car_cfg.damper, car_cfg.fidelity)
        self.car_configs[i] = car_cfg
        self.car_values[i] = cars.car_values(self.config if car_cfg is None else car_cfg, car)

    def passive_series(self, i: int) -> np.ndarray:
        """Per control step (rows), the comfort mean square (Wk-weighted or not, as the reward)
        and the squared relative tyre load of the passive damper on car ``i``'s road from rest."""
        if self._shadow is None:
            self._shadow = SimCore(self.config, 1)
        sh = self._shadow
        sh.roads[0] = self.roads[i]
        sh.ps[0], sh.cmd_maps[0], sh.y0s[0] = self.ps[i], self.cmd_maps[i], self.y0s[i]  # the same car
        if sh.oil_temperatures_c is not None:  # heated from the same start temperature, the same car's oil
            sh.oil_temperatures_c[0], sh.car_configs[0] = self.oil_temperatures_c[i], self.car_configs[i]
        sh.ys[0], sh.ks[0], sh.wk_zs[0] = self.y0s[i], 0, 0.0
        sh.cs[0] = sh.targets[0] = self.nominal_normalised(i)
        key = self.reward_model.comfort_column
        active = np.ones(1, dtype=bool)
        out = np.empty((self.max_steps, 2))
        for k in range(self.max_steps):
            sh._advance_physics(active, whose=f" (the passive reference of car {i})")
            out[k, 0] = sh.reports[0, key]
            out[k, 1] = sh.reports[0, kn.R_TYRE2]
        return out

    def nominal_normalised(self, i: int | None = None) -> np.ndarray:
        """Normalised actuator position (0 soft, 1 firm) of the damper's own valve setting, on car
        ``i``'s command map (None: the configured car's). The map's fixed column holds the
        damper's own setting (``command_map``)."""
        c = np.zeros(self.n_act)
        m = self.cmd_map if i is None else self.cmd_maps[i]
        nominal = m[:, kn.M_FIXED]
        for s in range(4):
            ch = int(m[s, kn.M_CHAN])
            if ch < 0:
                continue
            lo, hi = m[s, kn.M_LO], m[s, kn.M_HI]
            if m[s, kn.M_LOG] > 0:
                c[ch] = np.log(nominal[s] / lo) / np.log(hi / lo)
            else:
                c[ch] = (nominal[s] - lo) / (hi - lo)
        return np.clip(c, 0.0, 1.0)

    def nominal_action(self, i: int | None = None) -> np.ndarray:
        """The action (float32, -1 soft .. 1 firm) that holds the damper's own valve setting, on
        car ``i``'s command map (None: the configured car's)."""
        return (2.0 * self.nominal_normalised(i) - 1.0).astype(np.float32)

    def _initial_report(self, i: int) -> None:
        r = self.reports[i]
        r[:] = 0.0
        cfg = self.car_configs[i] or self.config  # the car's own damper and vehicle
        d = cfg.damper
        r[kn.R_PR] = r[kn.R_PH] = r[kn.R_PG] = r[kn.R_PEAK_P] = d.gas.pressure_pa
        r[kn.R_FD] = qc.static_damper_force(d)
        r[kn.R_FT] = cfg.vehicle.static_tyre_force_n
        u = np.zeros(4)
        kn._command(self.cs[i], self.cmd_maps[i], u)
        r[kn.R_U0:kn.R_U3 + 1] = u

    # --- step ---------------------------------------------------------------------------
    def step(self, actions: np.ndarray, active: np.ndarray,
             out: tuple[np.ndarray, np.ndarray] | None = None) -> tuple[np.ndarray, np.ndarray]:
        """One control step of the ``active`` cars under ``actions`` (rows in [-1, 1], float64):
        the valve targets, the physics, the observations and the reward terms. Returns every
        car's reward (0 for inactive cars) and whether its episode is truncated now, in ``out``
        (a float and a bool array of ``n``, reused by the single env) if given. A car
        whose physics fails raises ``SolverError`` (``failures="raise"``) or is flagged
        (``failed``), truncated, given reward 0 and left as before the step (``"flag"``).

        Unless the observation has a preview or velocity estimates (Python between the physics
        and the observation rows), the whole step is one compiled call (``stepper.control_step``),
        bit for bit what the Python path below computes."""
        if self._compiled_step:
            return self._step_compiled(actions, active, out)
        rewards, truncated = self._step_python(actions, active)
        if out is None:
            return rewards, truncated
        np.copyto(out[0], rewards)
        np.copyto(out[1], truncated)
        return out

    def _step_python(self, actions: np.ndarray, active: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``step`` with the observation (preview, velocity estimates) in Python."""
        cars = slice(None) if self.n == 1 and active[0] else cars_of(active)
        every = isinstance(cars, slice)  # all cars step: whole-array arithmetic
        stepper.valve_targets(active, actions, self.targets)
        failed = self._advance_physics(active)
        if failed is not None:
            active = active & ~failed
            cars = cars_of(active)
            every = False
        if every:
            self.steps += 1
            steps = self.steps
        else:
            self.steps += active
            steps = self.steps[cars]
        ids = self._all_ids if isinstance(cars, slice) else cars
        x_m = self.speeds[ids] * self.ks[ids] * self.h if self.observation_model.preview_m.size else None
        self.observation_model.measure_push(ids, self.reports, self.cs, x_m, self.profiles, steps)
        car_rewards = self.reward_model.step(cars, self.reports, actions, self.last_action, steps)
        if every:
            np.copyto(self.last_action, actions)
            return car_rewards, self.steps >= self.max_steps
        self.last_action[cars] = actions[cars]
        rewards = np.zeros(self.n)
        rewards[cars] = car_rewards
        truncated = active & (self.steps >= self.max_steps)
        if failed is not None:
            self.reward_model.terms[failed] = 0.0
            truncated |= failed
        return rewards, truncated

    def _step_compiled(self, actions: np.ndarray, active: np.ndarray,
                       out: tuple[np.ndarray, np.ndarray] | None) -> tuple[np.ndarray, np.ndarray]:
        """``step`` as one compiled call (``stepper.control_step``); failures as in ``_advance_physics``."""
        self._save_state()
        rewards, truncated = (np.empty(self.n), np.empty(self.n, dtype=bool)) if out is None else out
        if self.n > 1:
            with _PARALLEL_LOCK:
                bad = stepper.control_step(True, self.full, active, actions, self.max_steps, rewards, truncated,
                                           *self._step_args)
        else:
            bad = stepper.control_step(False, self.full, active, actions, self.max_steps, rewards, truncated,
                                       *self._step_args)
        if bad:
            failed = self._fail(active)
            self.reward_model.terms[failed] = 0.0
            truncated |= failed
            active = active & ~failed
        self._heat(active)
        return rewards, truncated

    def _measure(self, cars: Cars) -> np.ndarray:
        # the road position is only read for the preview (three array operations saved otherwise)
        x_m = self.speeds[cars] * self.ks[cars] * self.h if self.observation_model.preview_m.size else None
        return self.observation_model.measure(cars, self.reports, self.cs, x_m, self.profiles, self.steps[cars])

    def _advance_physics(self, active: np.ndarray, whose: str = "") -> np.ndarray | None:
        """The compiled control step of the active cars alone (no observations, no rewards).

        A physics failure (solver or health guard) raises ``SolverError`` with the reason, the
        time and the named state (``whose`` says whose car) under ``failures="raise"``; under
        ``"flag"`` the failed cars are put back as before the step and flagged, and their mask
        is returned (None when every car is healthy). Healthy cars advance either way."""
        self._save_state()
        # physics, health guard and road index in one compiled call (returns the failed cars' count)
        advance = _advance_batch_locked if self.n > 1 else kn.advance_serial
        if advance(self.full, active, *self._kernel_arrays):
            failed = self._fail(active, whose)
            self._heat(active & ~failed)
            return failed
        self._heat(active)
        return None

    def _save_state(self) -> None:
        """Under ``failures="flag"``: keep the state before a step, to put failed cars back."""
        if self.failures == "flag":
            for saved, now in zip(self._saved, (self.ys, self.cs, self.wk_zs, self.reports)):
                np.copyto(saved, now)

    def _fail(self, active: np.ndarray, whose: str = "") -> np.ndarray:
        """After a step in which active cars failed (their ``status``): raise ``SolverError`` for
        the first (``failures="raise"``), or name each failure, put the failed cars back as before
        the step (``_save_state``), flag them and return their mask (``"flag"``)."""
        bad = np.flatnonzero(active & (self.status != 0))
        if self.failures != "flag":
            raise self.solver_error(int(bad[0]), whose)
        for i in bad:
            self.failure_reasons[i] = self.failure_reason(int(i))
        for saved, now in zip(self._saved, (self.ys, self.cs, self.wk_zs, self.reports)):
            now[bad] = saved[bad]
        self.failed[bad] = True
        failed = np.zeros(self.n, dtype=bool)
        failed[bad] = True
        return failed

    def _heat(self, cars: np.ndarray) -> None:
        """The oil temperature of the cars that stepped, from the work done on their dampers."""
        if self.oil_temperatures_c is not None:
            dampers = [(c or self.config).damper for c in self.car_configs]
            thermal.advance_env_temperatures(self.oil_temperatures_c, self.reports[:, kn.R_EDISS], self.n_sub * self.h,
                                             dampers, self.ps[:, qc.N_VEHICLE:], cars)

    # --- physics failures ---------------------------------------------------------------
    @property
    def state_names(self) -> tuple[str, ...]:
        return ("z_s", "zdot_s", "z_u", "zdot_u") + dm.state_names(self.config.damper, self.config.fidelity)

    def solver_error(self, i: int, whose: str = "") -> SolverError:
        """The ``SolverError`` of car ``i``'s failed step: reason, time at the step's end, state."""
        t0, t1 = self.ks[i] * self.h, (self.ks[i] + self.n_sub) * self.h
        return SolverError(f"car {i}{whose}: physics failure in the control step {t0:.6g}-{t1:.6g} s: "
                           f"{self.failure_reason(i)}", t1, self.ys[i], self.state_names)

    def failure_reason(self, i: int) -> str:
        """What car ``i``'s failed step (its ``status``) did, in words: the stroke limit, a step the
        solver rejected, a numerical blow-up (non-finite values, a volume through zero inside the
        stroke) or the model's validity bound. Read the state before it is restored."""
        st = int(self.status[i])
        if st == fast_solver.BAD_VOLUME:  # the solver leaves y at the substep's start, ytmp at its stage
            y = self.ys[i]
            if kn.car_health(y, self.reports[i], self.ps[i]) == kn.H_VOLUME:
                return self._volume_reason(i, y, "the start of a substep")
            return self._volume_reason(i, self.ytmps[i], "a stage of a substep")
        if st == kn.H_VOLUME:
            return self._volume_reason(i, self.ys[i], "the step's end")
        if st == kn.H_PRESSURE:
            r, d = self.reports[i], self.config.damper
            p = max(r[kn.R_PEAK_P], r[kn.R_PR], r[kn.R_PH], r[kn.R_PG], r[kn.R_POR], r[kn.R_POC])
            bound = kn.VALIDITY_PRESSURE_FRACTION * d.fluid.bulk_modulus_pa
            return (f"validity bound: pressure {p / 1e6:.4g} MPa above {kn.VALIDITY_PRESSURE_FRACTION:g} x the oil's "
                    f"bulk modulus ({bound / 1e6:.4g} MPa), where the model's linearised oil state equation no "
                    f"longer holds")
        if st == kn.H_OIL:
            return (f"numerical blow-up: the chambers' oil changed by {self.reports[i, kn.R_OIL] * 1e6:+.4g} cm^3 "
                    f"in one control step (limit {kn.OIL_STEP_LIMIT_M3 * 1e6:g} cm^3; the ports and valves only "
                    f"move it between them): the integration lost oil")
        if st == kn.H_NON_FINITE:
            return "numerical blow-up: a non-finite state or output after a step the solver accepted"
        if st == fast_solver.NON_FINITE:
            return "numerical blow-up: a substep gave a non-finite state (step rejected)"
        if st == fast_solver.SINGULAR:
            return "step rejected: singular iteration matrix (numerical blow-up)"
        return f"solver status {st}"

    def _volume_reason(self, i: int, y: np.ndarray, where: str) -> str:
        """A chamber or the gas at zero volume in car ``i``'s state ``y``: the stroke limit if the
        stroke is outside the damper's travel, a numerical blow-up inside it otherwise."""
        x, v_g = qc.damper_stroke(y, self.ps[i]), qc.gas_volume(y, self.ps[i])
        lo, hi = self.config.damper.stroke_limits_m
        if not lo < x < hi:
            return (f"stroke limit: stroke {x * 1e3:.4g} mm at {where}, outside the damper's travel "
                    f"({lo * 1e3:.4g}, {hi * 1e3:.4g}) mm (the bump stops did not hold the car)")
        vol_r, vol_h = dm.chamber_volumes(x, v_g, self.ps[i, qc.N_VEHICLE:])
        what = ("gas volume" if not v_g > 0.0 else "head-side chamber volume" if not vol_h > 0.0
                else "rod-side chamber volume" if not vol_r > 0.0 else "a chamber or gas volume")
        return (f"numerical blow-up: {what} reached zero at {where} inside the stroke "
                f"(x = {x * 1e3:.4g} mm, gas volume {v_g:.4g} m^3)")

    # --- observations and info ----------------------------------------------------------
    def observations(self) -> np.ndarray:
        """Every car's current observation, float32 (rows)."""
        return self.observation_model.observations()

    def observation(self, i: int) -> np.ndarray:
        return self.observation_model.observation(i)

    def info(self, i: int) -> dict:
        """Car ``i``'s flat info (``shockenv.envs.info``): the same keys after a reset and a step."""
        return info_.car_info(self, i)

    def car_infos(self) -> list[dict]:
        """Every car's flat info (``info(i)`` for each car), read in one pass."""
        return info_.car_infos(self)

    def infos(self, mask: np.ndarray) -> dict:
        """All cars' infos in Gymnasium's vector layout, ``mask`` marking the cars they are set for."""
        return info_.batch_info(self, mask)
