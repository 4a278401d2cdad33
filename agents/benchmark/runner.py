"""The runner: episodes (controller x scenario jobs) on a process pool, in this process, or on Ray.

Every job starts from a fresh copy of its controller on a seeded reset of a worker's
environment, so a job's numbers do not depend on which worker ran it, the jobs before it or
the order they finish in: the engines give the same results bit for bit
(``tests/integration/test_benchmark_ray.py``).

* ``engine="pool"`` (default): ``workers`` processes on this machine (spawn start method, no
  fork of a process that may hold numba threads; ``workers=1`` runs here).
* ``engine="ray"``: ``workers`` Ray actors, each holding one environment; ``address`` joins an
  existing cluster (``ray.init(address=...)``), None starts a local instance. Needs the ``ray``
  extra, and the cluster's nodes need shockenv (and any custom controller's module) installed.
"""

from __future__ import annotations

import copy
import math
import multiprocessing
import sys
import time
from collections.abc import Mapping, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from typing import Any

import numpy as np

from shockenv.config import to_mapping
from shockenv.scenario import Scenario

from ..base import rollout
from ._json import jsonable
from .metrics import episode_metrics

ENGINES = ("pool", "ray")

#: series kept per event kind, for the plots (time traces over a hump, transmissibility)
TRACES = {
    "speed_hump": ("time_s", "acc_sprung_mps2", "tyre_force_n", "travel_m", "road_height_m"),
    "swept_sine": ("time_s", "road_height_m", "acc_sprung_mps2", "tyre_force_n"),
}


@dataclass(frozen=True)
class Job:
    """One episode: ``controller`` (named ``controller_name``) on ``scenario``; ``traces``: keep the
    plot series of hump and sweep scenarios."""

    index: int
    controller_name: str
    controller: Any
    scenario: Scenario
    traces: bool = True


@dataclass
class Outcome:
    index: int
    metrics: dict[str, float] | None
    traces: dict[str, np.ndarray] | None
    error: str | None
    elapsed_s: float


class Worker:
    """One environment and a road cache; runs jobs one after the other."""

    def __init__(self, env_kwargs: Mapping[str, Any]) -> None:
        self._env_kwargs = dict(env_kwargs)
        self._envs: dict[tuple[str, ...], Any] = {}
        self.env = self.env_for(())
        self._roads: dict[Scenario, Any] = {}

    def env_for(self, overrides: tuple[str, ...]):
        """The benchmark's env, or that env with a controller's own ``env_overrides`` on top (the
        oracle's instant valve): the same roads and car, only what the controller says differs."""
        if overrides not in self._envs:
            from shockenv.envs import MonoShockEnv

            from shockenv.config import parse_overrides

            kwargs = dict(self._env_kwargs)
            if overrides:  # the controller's overrides last, so they win
                kwargs["overrides"] = dict([*parse_overrides(kwargs.get("overrides")), *parse_overrides(overrides)])
            self._envs[overrides] = MonoShockEnv(**kwargs)
        return self._envs[overrides]

    def run(self, job: Job) -> Outcome:
        from shockenv.envs.cars import CAR_KEYS
        from shockenv.solvers import SolverError

        started = time.perf_counter()
        env, sc = self.env_for(tuple(getattr(job.controller, "env_overrides", ()))), job.scenario
        cfg = env.config
        if sc not in self._roads:
            if len(self._roads) > 64:
                self._roads.clear()
            self._roads[sc] = sc.road_profile(n_min_cycles_per_m=cfg.road.n_min_cycles_per_m,
                                              n_max_cycles_per_m=cfg.road.n_max_cycles_per_m)
        steps = sc.n_steps(cfg.control_rate_hz)
        if steps > env.core.max_steps:
            raise ValueError(f"scenario {sc.name!r} needs {steps} steps; the env stops after {env.core.max_steps}")
        controller = copy.deepcopy(job.controller)  # a fresh controller per episode
        try:
            episode = rollout(env, controller, seed=sc.seed, scenario_name=sc.name, max_steps=steps,
                              options=sc.with_profile(self._roads[sc]).options)
        except SolverError as exc:
            return Outcome(job.index, None, None, f"{type(exc).__name__}: {exc}", time.perf_counter() - started)
        # the episode's own car (a scenario may pin one, shockenv.scenario.CarVariant): its static tyre load
        metrics = episode_metrics(episode, float(env.core.car_values[0, CAR_KEYS.index("car_static_tyre_force_n")]))
        traces = None
        if job.traces and sc.kind in TRACES:
            traces = {k: np.asarray(episode.series[k], dtype=float) for k in TRACES[sc.kind]}
            traces["valve_position"] = np.asarray(episode.valve_position, dtype=float)
        return Outcome(job.index, metrics, traces, None, time.perf_counter() - started)


_WORKER: Worker | None = None


def _init_worker(env_kwargs: Mapping[str, Any]) -> None:
    global _WORKER
    _WORKER = Worker(env_kwargs)


def _run_job(job: Job) -> Outcome:
    assert _WORKER is not None, "worker not initialised"
    return _WORKER.run(job)


class Progress:
    """tqdm if importable, else one plain line per finished job (stderr)."""

    def __init__(self, total: int, enabled: bool, desc: str = "benchmark") -> None:
        self.total, self.enabled, self.done = total, enabled, 0
        self._bar = None
        if enabled:
            try:
                from tqdm import tqdm
            except ImportError:
                tqdm = None
            if tqdm is not None:
                self._bar = tqdm(total=total, desc=desc, unit="episode", file=sys.stderr, leave=False)

    def update(self, job: Job, outcome: Outcome) -> None:
        self.done += 1
        if not self.enabled:
            return
        if self._bar is not None:
            self._bar.set_postfix_str(f"{job.controller_name} / {job.scenario.name}", refresh=False)
            self._bar.update(1)
        else:
            state = "FAILED" if outcome.error else f"{outcome.elapsed_s:.2f} s"
            print(f"[{self.done}/{self.total}] {job.controller_name} on {job.scenario.name}: {state}",
                  file=sys.stderr, flush=True)

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()


def check_engine(engine: str, address: str | None) -> None:
    """ValueError for an unknown engine or an address without Ray; ImportError naming the extra."""
    if engine not in ENGINES:
        raise ValueError(f"engine = {engine!r}: must be one of {ENGINES}")
    if address is not None and engine != "ray":
        raise ValueError(f"address = {address!r}: only the 'ray' engine joins a cluster")
    if engine == "ray":
        try:
            import ray  # noqa: F401
        except ImportError as exc:
            raise ImportError(f"engine 'ray' needs Ray (pip install \"shockenv[ray]\"): {exc}") from None


def run_jobs(jobs: Sequence[Job], env_kwargs: Mapping[str, Any], *, workers: int = 2, engine: str = "pool",
             address: str | None = None, progress: bool = True, desc: str = "benchmark") -> list[Outcome]:
    """Run ``jobs``; the outcomes in job-index order (``jobs[i].index == i``)."""
    check_engine(engine, address)
    if not (isinstance(workers, int) and workers >= 1):
        raise ValueError(f"workers = {workers!r}: must be an integer >= 1")
    if not jobs:
        return []
    # long episodes first, so the last jobs are short; results are collected by index
    order = sorted(jobs, key=lambda j: (-j.scenario.duration_s, j.index))
    outcomes: list[Outcome | None] = [None] * len(jobs)
    bar = Progress(len(jobs), progress, desc)
    try:
        if engine == "ray":
            for job, out in _ray_jobs(order, env_kwargs, workers, address):
                outcomes[out.index] = out
                bar.update(job, out)
        elif workers == 1 or len(jobs) == 1:
            worker = Worker(env_kwargs)
            for job in order:
                outcomes[job.index] = worker.run(job)
                bar.update(job, outcomes[job.index])
        else:
            ctx = multiprocessing.get_context("spawn")  # no fork of a process holding numba threads
            with ProcessPoolExecutor(max_workers=min(workers, len(jobs)), mp_context=ctx,
                                     initializer=_init_worker, initargs=(dict(env_kwargs),)) as pool:
                futures = {pool.submit(_run_job, job): job for job in order}
                for fut in as_completed(futures):
                    out = fut.result()
                    outcomes[out.index] = out
                    bar.update(futures[fut], out)
    finally:
        bar.close()
    assert all(o is not None for o in outcomes)
    return outcomes  # type: ignore[return-value]


def _ray_jobs(order: Sequence[Job], env_kwargs: Mapping[str, Any], workers: int, address: str | None):
    """(job, outcome) as Ray actors finish them; Ray is started here and shut down after if it was not
    running."""
    import ray
    from ray.util import ActorPool

    started_here = not ray.is_initialized()
    if started_here:
        ray.init(address=address, include_dashboard=False, log_to_driver=False, ignore_reinit_error=True)
    try:
        actor = ray.remote(num_cpus=1)(Worker)
        actors = [actor.remote(dict(env_kwargs)) for _ in range(min(workers, len(order)))]
        pool = ActorPool(actors)
        by_index = {job.index: job for job in order}
        for out in pool.map_unordered(lambda a, job: a.run.remote(job), list(order)):
            yield by_index[out.index], out
    finally:
        if started_here:
            ray.shutdown()


def env_summary(env_kwargs: Mapping[str, Any]) -> dict[str, Any]:
    """The env the jobs ran in: fidelity, rates, vehicle, damper, the whole config."""
    from shockenv.envs import make_config

    cfg = make_config(**{k: v for k, v in env_kwargs.items() if k != "render_mode"})
    v = cfg.vehicle
    return {
        "kwargs": {k: jsonable(val) for k, val in env_kwargs.items()},
        "fidelity": cfg.fidelity,
        "control_rate_hz": cfg.control_rate_hz,
        "physics_step_s": cfg.physics_step_s,
        "vehicle": v.name,
        "damper": cfg.damper.name,
        "static_tyre_force_n": v.static_tyre_force_n,
        "body_frequency_hz": v.body_frequency_hz,
        "wheel_hop_frequency_hz": v.wheel_hop_frequency_hz,
        "invariant_frequency_hz": math.sqrt(v.tyre_stiffness_npm / v.unsprung_mass_kg) / (2 * math.pi),
        "action_mode": cfg.action.mode,
        "config": to_mapping(cfg),
    }
