"""The controller benchmark: every controller on every scenario of a fixed, seeded suite.

A *suite* (``configs/benchmark/*.yaml``) lists scenarios (:class:`shockenv.scenario.Scenario`,
the type the env's reset options and the training evaluation use too), each a road at a speed
for a fixed duration: an ISO 8608 random road (class and road seed) or a deterministic event (speed hump,
pothole, step, swept sine) behind a flat lead-in, and a ``split``: ``tuning`` (the roads gains
may be tuned on) or ``heldout`` (only for evaluation). :func:`run_benchmark` runs each
controller on each scenario in ``workers`` processes (one environment per process, created
once), computes the ride, road-holding and damper metrics of every episode
(:func:`episode_metrics`: the metric set :data:`shockenv.metrics.METRICS`), each relative to ``passive_nominal`` on the same scenario, and
their means per split. :func:`write_results` writes ``results.json``, ``results.csv``,
``summary.md``, ``traces.npz`` and the plots.

>>> from shockenv.agents.benchmark import run_benchmark, write_results
>>> result = run_benchmark(["passive_nominal", "skyhook"], "ci", env_kwargs={"fidelity": "reduced"})
... # doctest: +SKIP
>>> write_results(result, "benchmark_out")  # doctest: +SKIP

Everything is deterministic: the roads are built from the scenario's own parameters (the ISO
road from its ``road_seed``), every reset is seeded, the controllers are deterministic and
each episode starts from a fresh copy of its controller, so the same inputs give the same
numbers whatever the number of workers or the order the jobs finish in.
"""

from __future__ import annotations

import copy
import csv
import dataclasses
import json
import math
import multiprocessing
import re
import sys
import time
from collections.abc import Mapping, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from shockenv.config import ConfigError, from_mapping, load_yaml_file, to_mapping
from shockenv.metrics import METRIC_KEYS, METRICS, Metric, from_env_steps
from shockenv.resources import config_dir
from shockenv.scenario import SPLITS, Scenario

from .base import Controller, Episode, rollout
from .controllers import (AGENT_DIR, DEFAULT_CONTROLLERS, PASSIVE_SETTINGS, available_controllers,  # noqa: F401
                          controller_gains, make_controller)

__all__ = [
    "AGENT_DIR", "DEFAULT_CONTROLLERS", "KEY_METRICS", "METRIC_KEYS", "METRICS", "PASSIVE_SETTINGS",
    "REFERENCE", "SPLITS", "SUITE_DIR", "BenchmarkResult", "Metric", "Scenario", "Suite",
    "aggregate", "available_controllers", "controller_gains", "episode_metrics", "load_suite",
    "make_controller", "plot_bars", "plot_hump", "plot_transmissibility", "relative_metrics", "relative_pct",
    "resolve_controllers", "run_benchmark", "transmissibility", "write_results",
]

SUITE_DIR = config_dir("benchmark")

#: the controller every metric is compared with
REFERENCE = "passive_nominal"

# --------------------------------------------------------------------------- scenarios
_NAME = re.compile(r"^[A-Za-z0-9_.\-]+$")
#: duration of a suite scenario that does not give its own [s]
DEFAULT_DURATION_S = 10.0


@dataclass(frozen=True)
class Suite:
    """A named list of benchmark scenarios with unique names."""

    name: str
    scenarios: tuple[Scenario, ...]
    description: str = ""

    def __post_init__(self) -> None:
        if not self.scenarios:
            raise ValueError(f"suite {self.name!r}: scenarios must not be empty")
        fixed = []
        for sc in self.scenarios:
            if not isinstance(sc, Scenario):
                raise TypeError(f"suite {self.name!r}: expected Scenario items, got {type(sc).__name__}")
            if sc.duration_s is None:
                sc = dataclasses.replace(sc, duration_s=DEFAULT_DURATION_S)
            fixed.append(sc.require(fixed=True, split=True, named=True, duration=True))
        object.__setattr__(self, "scenarios", tuple(fixed))
        names = [s.name for s in self.scenarios]
        dupes = sorted({n for n in names if names.count(n) > 1})
        if dupes:
            raise ValueError(f"suite {self.name!r}: duplicate scenario name(s) {dupes}")

    def select(self, split: str = "all") -> Suite:
        """The scenarios of one split (``tuning``, ``heldout``) or all of them (``all``)."""
        if split == "all":
            return self
        if split not in SPLITS:
            raise ValueError(f"split = {split!r}: must be 'all' or one of {SPLITS}")
        chosen = tuple(s for s in self.scenarios if s.split == split)
        if not chosen:
            raise ValueError(f"suite {self.name!r} has no {split!r} scenario")
        return dataclasses.replace(self, scenarios=chosen)

    @property
    def max_duration_s(self) -> float:
        return max(s.duration_s for s in self.scenarios)

    def __getitem__(self, name: str) -> Scenario:
        for s in self.scenarios:
            if s.name == name:
                return s
        raise KeyError(name)


def load_suite(spec: str | Path | Suite | Mapping) -> Suite:
    """A suite from a name in ``configs/benchmark/`` (``full``, ``ci``), a YAML path or a mapping.

    Raises :class:`shockenv.config.ConfigError` (naming the file and key) on a missing file,
    an unknown or missing key, a wrong type or an invalid scenario.
    """
    if isinstance(spec, Suite):
        return spec
    if isinstance(spec, Mapping):
        _no_profiles(spec)
        return from_mapping(Suite, spec)
    path = Path(spec)
    if not path.suffix and not path.exists():
        path = SUITE_DIR / f"{spec}.yaml"
        if not path.is_file():
            known = sorted(p.stem for p in SUITE_DIR.glob("*.yaml"))
            raise ConfigError(f"no benchmark suite {str(spec)!r}: not a file and not one of {known}")
    if not path.is_file():
        raise ConfigError(f"{path}: no such suite file")
    data = load_yaml_file(path)
    try:
        _no_profiles(data)
        return from_mapping(Suite, data)
    except ConfigError as exc:
        raise ConfigError(f"{path}: {exc}") from None


def _no_profiles(data: Any) -> None:
    """A suite file describes its roads; a ``profile`` (a RoadProfile object) cannot be written in one."""
    items = data.get("scenarios") if isinstance(data, Mapping) else None
    for i, item in enumerate(items if isinstance(items, (list, tuple)) else ()):
        if isinstance(item, Mapping) and item.get("profile") is not None:
            raise ConfigError(f"scenarios[{i}].profile: a road profile cannot be given in a suite file "
                              f"(describe the road with kind and its parameters)")


def resolve_controllers(controllers: Sequence[str] | Mapping[str, Any] | None,
                        agents_dir: str | Path | None = None) -> dict[str, Controller]:
    """Name -> controller instance, ``passive_nominal`` (the reference) always first.

    ``controllers``: names (see :func:`available_controllers`), or a mapping name -> a
    Controller instance (used as is; it must pickle for ``workers > 1``), a mapping of gains
    for a known name, or None (that name's defaults and YAML). None means
    :data:`DEFAULT_CONTROLLERS`.
    """
    if controllers is None:
        controllers = list(DEFAULT_CONTROLLERS)
    if isinstance(controllers, str):
        controllers = [controllers]
    items = list(controllers.items()) if isinstance(controllers, Mapping) else [(n, None) for n in controllers]
    out: dict[str, Controller] = {}
    for name, spec in items:
        if not isinstance(name, str) or not _NAME.match(name):
            raise ValueError(f"controller name {name!r}: must be letters, digits, '_', '-' or '.'")
        if name in out:
            raise ValueError(f"controller {name!r} given twice")
        if spec is None or isinstance(spec, Mapping):
            out[name] = make_controller(name, spec, agents_dir=agents_dir)
        elif callable(getattr(spec, "act", None)) and callable(getattr(spec, "reset", None)):
            out[name] = spec
        else:
            raise TypeError(f"controller {name!r}: expected a Controller, a mapping of gains or None, "
                            f"got {type(spec).__name__}")
    if REFERENCE not in out:
        out = {REFERENCE: make_controller(REFERENCE, agents_dir=agents_dir), **out}
    else:
        out = {REFERENCE: out.pop(REFERENCE), **out}
    return out


def _controller_params(controller: Any) -> dict[str, Any]:
    if dataclasses.is_dataclass(controller):
        return {f.name: _jsonable(getattr(controller, f.name)) for f in dataclasses.fields(controller) if f.init}
    return {"type": type(controller).__name__}


# --------------------------------------------------------------------------- metrics
#: metrics of the bar chart and the summary's % columns
KEY_METRICS = ("wk_rms_mps2", "vdv_mps175", "tyre_load_rms_rel", "tyre_load_peak_rel", "travel_rms_m",
               "travel_peak_m", "damper_energy_j")


def episode_metrics(episode: Episode, static_tyre_force_n: float) -> dict[str, float]:
    """Every metric of :data:`shockenv.metrics.METRICS` for one recorded episode
    (:func:`shockenv.metrics.from_env_steps`), keyed by :data:`METRIC_KEYS`."""
    if np.size(episode.series.get("wk_acc_sq_mean_m2ps4", ())) == 0:
        raise ValueError(f"episode {episode.controller!r} on {episode.scenario!r} has no steps")
    m = from_env_steps(episode.series, episode.dt_s, static_tyre_force_n, episode.valve_position).as_dict()
    return {k: float(m[k]) for k in METRIC_KEYS}


def relative_pct(value: float, reference: float) -> float:
    """``100 (value / reference - 1)``: 0 when both are 0, NaN when only the reference is 0."""
    if not (math.isfinite(value) and math.isfinite(reference)):
        return math.nan
    if reference == 0.0:
        return 0.0 if value == 0.0 else math.nan
    return 100.0 * (value / reference - 1.0)


def relative_metrics(metrics: Mapping[str, float], reference: Mapping[str, float]) -> dict[str, float]:
    """Every metric relative to the reference's on the same scenario, in %."""
    return {k: relative_pct(metrics[k], reference[k]) for k in metrics}


def _nanmean(values: Sequence[float]) -> float:
    finite = [v for v in values if math.isfinite(v)]
    return float(np.mean(finite)) if finite else math.nan


def aggregate(metrics: Mapping[str, Mapping[str, Mapping[str, float]]],
              relative: Mapping[str, Mapping[str, Mapping[str, float]]],
              scenarios: Sequence[Scenario]) -> dict[str, dict[str, dict[str, Any]]]:
    """Per split (and ``all``) and controller: means over the split's scenarios.

    ``mean``: mean of the absolute values; ``mean_relative_pct``: mean of the per-scenario
    values relative to passive nominal (scenarios where it is undefined, a zero reference, are
    left out); ``n_scenarios``.
    """
    out: dict[str, dict[str, dict[str, Any]]] = {}
    groups = {split: [s.name for s in scenarios if s.split == split] for split in SPLITS}
    groups["all"] = [s.name for s in scenarios]
    for split, names in groups.items():
        if not names:
            continue
        out[split] = {}
        for ctrl, per in metrics.items():
            out[split][ctrl] = {
                "n_scenarios": len(names),
                "mean": {k: _nanmean([per[n][k] for n in names]) for k in METRIC_KEYS},
                "mean_relative_pct": {k: _nanmean([relative[ctrl][n][k] for n in names]) for k in METRIC_KEYS},
            }
    return out


def transmissibility(x: np.ndarray, y: np.ndarray, fs_hz: float, f_min_hz: float, f_max_hz: float, *,
                     bands_per_octave: int = 6, segment_s: float = 20.0) -> dict[str, np.ndarray]:
    """|H(f)| from input ``x`` to output ``y`` by Welch cross-spectra, averaged in fractional-octave bands.

    ``H1 = sum P_xy / sum P_xx`` over the Welch bins of each band (Hann, ``segment_s`` long,
    75 % overlap), so the segments of a sweep weigh by the excitation they hold; ``coherence``
    is ``|sum P_xy|^2 / (sum P_xx sum P_yy)``. Bands narrower than a bin take the nearest bin.
    """
    from scipy import signal

    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    nperseg = int(min(x.size, 2 ** round(math.log2(max(segment_s * fs_hz, 16)))))
    kw = dict(fs=fs_hz, window="hann", nperseg=nperseg, noverlap=3 * nperseg // 4, detrend="constant")
    f, pxy = signal.csd(x, y, **kw)
    _, pxx = signal.welch(x, **kw)
    _, pyy = signal.welch(y, **kw)
    lo, hi = min(f_min_hz, f_max_hz), min(max(f_min_hz, f_max_hz), 0.5 * fs_hz)
    n_bands = max(int(math.ceil(math.log2(hi / lo) * bands_per_octave - 1e-9)), 1)
    edges = lo * 2.0 ** (np.arange(n_bands + 1) / bands_per_octave)
    edges[-1] = hi
    centres = np.sqrt(edges[:-1] * edges[1:])
    gain, coh = np.zeros(n_bands), np.zeros(n_bands)
    for i in range(n_bands):
        m = (f >= edges[i]) & (f < edges[i + 1])
        if not m.any():
            m = np.zeros(f.size, dtype=bool)
            m[int(np.argmin(np.abs(f - centres[i])))] = True
        sxy, sxx, syy = pxy[m].sum(), pxx[m].sum(), pyy[m].sum()
        gain[i] = abs(sxy) / sxx if sxx > 0 else math.nan
        coh[i] = abs(sxy) ** 2 / (sxx * syy) if sxx > 0 and syy > 0 else math.nan
    return {"f_hz": centres, "gain": gain, "coherence": coh}


# --------------------------------------------------------------------------- the runner
#: series kept per event kind, for the plots (time traces over a hump, transmissibility)
_TRACES = {
    "speed_hump": ("time_s", "acc_sprung_mps2", "tyre_force_n", "travel_m", "road_height_m"),
    "swept_sine": ("time_s", "road_height_m", "acc_sprung_mps2", "tyre_force_n"),
}


@dataclass(frozen=True)
class _Job:
    index: int
    controller_name: str
    controller: Any
    scenario: Scenario


@dataclass
class _Outcome:
    index: int
    metrics: dict[str, float] | None
    traces: dict[str, np.ndarray] | None
    error: str | None
    elapsed_s: float


class _Worker:
    """One environment and a road cache; runs jobs one after the other."""

    def __init__(self, env_kwargs: Mapping[str, Any]) -> None:
        from shockenv.envs import MonoShockEnv

        self.env = MonoShockEnv(**dict(env_kwargs))
        self._roads: dict[Scenario, Any] = {}

    def run(self, job: _Job) -> _Outcome:
        from shockenv.solvers import SolverError

        started = time.perf_counter()
        env, sc = self.env, job.scenario
        cfg = env.config
        if sc not in self._roads:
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
            return _Outcome(job.index, None, None, f"{type(exc).__name__}: {exc}", time.perf_counter() - started)
        metrics = episode_metrics(episode, cfg.vehicle.static_tyre_force_n)
        traces = None
        if sc.kind in _TRACES:
            traces = {k: np.asarray(episode.series[k], dtype=float) for k in _TRACES[sc.kind]}
            traces["valve_position"] = np.asarray(episode.valve_position, dtype=float)
        return _Outcome(job.index, metrics, traces, None, time.perf_counter() - started)


_WORKER: _Worker | None = None


def _init_worker(env_kwargs: Mapping[str, Any]) -> None:
    global _WORKER
    _WORKER = _Worker(env_kwargs)


def _run_job(job: _Job) -> _Outcome:
    assert _WORKER is not None, "worker not initialised"
    return _WORKER.run(job)


class _Progress:
    """tqdm if importable, else one plain line per finished job (stderr)."""

    def __init__(self, total: int, enabled: bool) -> None:
        self.total, self.enabled, self.done = total, enabled, 0
        self._bar = None
        if enabled:
            try:
                from tqdm import tqdm
            except ImportError:
                tqdm = None
            if tqdm is not None:
                self._bar = tqdm(total=total, desc="benchmark", unit="episode", file=sys.stderr, leave=False)

    def update(self, job: _Job, outcome: _Outcome) -> None:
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


def _env_summary(env_kwargs: Mapping[str, Any]) -> dict[str, Any]:
    from shockenv.envs import make_config

    cfg = make_config(**{k: v for k, v in env_kwargs.items() if k != "render_mode"})
    v = cfg.vehicle
    return {
        "kwargs": {k: _jsonable(val) for k, val in env_kwargs.items()},
        "fidelity": cfg.fidelity,
        "control_rate_hz": cfg.control_rate_hz,
        "physics_step_s": cfg.physics_step_s,
        "vehicle": v.name,
        "damper": cfg.damper.name,
        "static_tyre_force_n": v.static_tyre_force_n,
        "body_frequency_hz": v.body_frequency_hz,
        "wheel_hop_frequency_hz": v.wheel_hop_frequency_hz,
        "invariant_frequency_hz": math.sqrt(v.tyre_stiffness_npm / v.unsprung_mass_kg) / (2 * math.pi),
        "config": to_mapping(cfg),
    }


@dataclass
class BenchmarkResult:
    """Everything a benchmark run produced; nested dicts are keyed controller, then scenario.

    ``metrics[c][s][key]`` (see :data:`METRICS`), ``relative_pct[c][s][key]`` (vs
    passive nominal, %; NaN where undefined), ``aggregates[split][c]`` (see
    :func:`aggregate`), ``transmissibility[s][c]`` (swept-sine scenarios: ``f_hz``,
    ``acc_gain`` [(m/s^2)/m], ``tyre_gain`` [N/m], coherences), ``traces[s][c]`` (hump and
    swept-sine series), ``failures[c][s]`` (solver errors; those metrics are NaN).
    """

    suite: Suite
    controllers: tuple[str, ...]
    controller_params: dict[str, dict[str, Any]]
    env: dict[str, Any]
    metrics: dict[str, dict[str, dict[str, float]]]
    relative_pct: dict[str, dict[str, dict[str, float]]]
    aggregates: dict[str, dict[str, dict[str, Any]]]
    transmissibility: dict[str, dict[str, dict[str, np.ndarray]]]
    traces: dict[str, dict[str, dict[str, np.ndarray]]] = field(repr=False)
    failures: dict[str, dict[str, str]]
    workers: int
    elapsed_s: float

    @property
    def scenarios(self) -> tuple[Scenario, ...]:
        return self.suite.scenarios

    @property
    def splits(self) -> tuple[str, ...]:
        return tuple(s for s in SPLITS if s in self.aggregates)

    def rows(self) -> list[dict[str, Any]]:
        """One flat row per controller x scenario, CSV columns with units."""
        rows = []
        for c in self.controllers:
            for sc in self.scenarios:
                row: dict[str, Any] = {"controller": c, "scenario": sc.name, "split": sc.split, "kind": sc.kind,
                                       "speed [m/s]": sc.speed_mps, "duration [s]": sc.duration_s}
                for m in METRICS:
                    row[m.key] = self.metrics[c][sc.name][m.key]
                for m in METRICS:
                    row[f"{m.key} vs {REFERENCE} [%]"] = self.relative_pct[c][sc.name][m.key]
                row["failure"] = self.failures.get(c, {}).get(sc.name, "")
                rows.append(row)
        return rows

    def to_dict(self) -> dict[str, Any]:
        """The JSON document (NaN as null; traces are in traces.npz, not here)."""
        return _jsonable({
            "suite": to_mapping(self.suite),
            "reference": REFERENCE,
            "controllers": list(self.controllers),
            "controller_params": self.controller_params,
            "env": self.env,
            "metric_definitions": [dataclasses.asdict(m) for m in METRICS],
            "metrics": self.metrics,
            "relative_pct": self.relative_pct,
            "aggregates": self.aggregates,
            "transmissibility": self.transmissibility,
            "failures": self.failures,
            "workers": self.workers,
            "elapsed_s": self.elapsed_s,
        })

    def summary_markdown(self) -> str:
        """Markdown tables per split: controllers as rows, key metrics with their % vs passive nominal."""
        cols = [("wk_rms_mps2", "a_w r.m.s. [m/s²]", 1.0, "{:.3f}", True),
                ("vdv_mps175", "VDV [m/s^1.75]", 1.0, "{:.3f}", True),
                ("tyre_load_rms_rel", "tyre load r.m.s. [-]", 1.0, "{:.4f}", True),
                ("tyre_load_peak_rel", "tyre load peak [-]", 1.0, "{:.3f}", True),
                ("travel_peak_m", "travel peak [mm]", 1e3, "{:.1f}", True),
                ("damper_energy_j", "damper energy [J]", 1.0, "{:.0f}", True),
                ("bump_stop_contacts_count", "bump-stop contacts", 1.0, "{:.2f}", False),
                ("lift_off_time_frac", "lift-off [% time]", 100.0, "{:.2f}", False),
                ("valve_activity_per_s", "valve activity [1/s]", 1.0, "{:.2f}", False)]
        lines = [f"# Controller benchmark: suite `{self.suite.name}`", "",
                 f"{len(self.controllers)} controllers x {len(self.scenarios)} scenarios, "
                 f"{self.env['fidelity']} fidelity, vehicle `{self.env['vehicle']}`, damper `{self.env['damper']}`; "
                 f"{self.elapsed_s:.1f} s on {self.workers} worker(s).", "",
                 "Cells: mean over the split's scenarios, and in brackets the mean of the per-scenario change "
                 f"relative to `{REFERENCE}` on the same scenario (lower is better for all but damper energy).", ""]
        for split in (*self.splits, *(["all"] if len(self.splits) > 1 else [])):
            agg = self.aggregates[split]
            n = next(iter(agg.values()))["n_scenarios"]
            lines += [f"## {split} ({n} scenarios)", "",
                      "| controller | " + " | ".join(c[1] for c in cols) + " |",
                      "|---|" + "---:|" * len(cols)]
            for c in self.controllers:
                cells = []
                for key, _, scale, fmt, with_rel in cols:
                    v = agg[c]["mean"][key]
                    text = "n/a" if not math.isfinite(v) else fmt.format(v * scale)
                    r = agg[c]["mean_relative_pct"][key]
                    if with_rel and math.isfinite(r):
                        text += f" ({r:+.1f} %)"
                    cells.append(text)
                lines.append(f"| {c} | " + " | ".join(cells) + " |")
            lines.append("")
        if any(self.failures.values()):
            lines += ["## Failed episodes", ""]
            for c, per in self.failures.items():
                for s, msg in per.items():
                    lines.append(f"- {c} on {s}: {msg}")
            lines.append("")
        return "\n".join(lines)


def _jsonable(obj: Any) -> Any:
    if isinstance(obj, Mapping):
        return {str(k): _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return _jsonable(obj.tolist())
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return _jsonable(to_mapping(obj))
    if isinstance(obj, (bool, np.bool_)):
        return bool(obj)
    if isinstance(obj, (int, np.integer)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        return float(obj) if math.isfinite(obj) else None
    if obj is None or isinstance(obj, str):
        return obj
    return str(obj)


def run_benchmark(controllers: Sequence[str] | Mapping[str, Any] | None, suite: Suite | str | Path,
                  env_kwargs: Mapping[str, Any] | None = None, workers: int = 2, progress: bool = True, *,
                  agents_dir: str | Path | None = None) -> BenchmarkResult:
    """Run every controller on every scenario of ``suite``.

    Parameters
    ----------
    controllers : list of str or dict
        Names (:func:`available_controllers`; None: :data:`DEFAULT_CONTROLLERS`) or a mapping,
        see :func:`resolve_controllers`. ``passive_nominal`` is added if missing: it is the
        reference of every relative metric.
    suite : Suite, str or Path
        A suite, its name in ``configs/benchmark/`` or a YAML path (see :func:`load_suite`).
    env_kwargs : dict, optional
        Keyword arguments of ``MonoShockEnv`` (e.g. ``fidelity``); ``episode_duration_s`` is set
        to the longest scenario (a given value must cover it).
    workers : int
        Processes; 1 runs in this process. Jobs are spread with a ProcessPoolExecutor (spawn
        start method: no fork of a process that may hold numba threads), each process creating
        its environment once. As with any spawn pool, a script that calls this with
        ``workers > 1`` needs the ``if __name__ == "__main__":`` guard.
    progress : bool
        A progress bar (tqdm) or one line per episode on stderr.
    agents_dir : path, optional
        Where controller gain files live (default ``configs/agents/``).

    Returns
    -------
    BenchmarkResult
    """
    if not (isinstance(workers, int) and workers >= 1):
        raise ValueError(f"workers = {workers!r}: must be an integer >= 1")
    started = time.perf_counter()
    suite = load_suite(suite)
    ctrls = resolve_controllers(controllers, agents_dir)
    kwargs = dict(env_kwargs or {})
    longest = suite.max_duration_s
    if kwargs.get("episode_duration_s") is not None and kwargs["episode_duration_s"] < longest - 1e-9:
        raise ValueError(f"env_kwargs episode_duration_s = {kwargs['episode_duration_s']!r} is shorter than "
                         f"the longest scenario ({longest:g} s)")
    kwargs.setdefault("episode_duration_s", longest)
    kwargs["episode_duration_s"] = max(float(kwargs["episode_duration_s"]), longest)
    env_info = _env_summary(kwargs)

    jobs = [_Job(i, name, ctrl, sc) for i, (name, ctrl, sc) in
            enumerate((n, c, s) for n, c in ctrls.items() for s in suite.scenarios)]
    # long episodes first, so the pool's last jobs are short; results are collected by index
    order = sorted(jobs, key=lambda j: (-j.scenario.duration_s, j.index))
    outcomes: list[_Outcome | None] = [None] * len(jobs)
    bar = _Progress(len(jobs), progress)
    try:
        if workers == 1 or len(jobs) == 1:
            worker = _Worker(kwargs)
            for job in order:
                outcomes[job.index] = worker.run(job)
                bar.update(job, outcomes[job.index])
        else:
            ctx = multiprocessing.get_context("spawn")  # no fork of a process holding numba threads
            with ProcessPoolExecutor(max_workers=min(workers, len(jobs)), mp_context=ctx,
                                     initializer=_init_worker, initargs=(kwargs,)) as pool:
                futures = {pool.submit(_run_job, job): job for job in order}
                for fut in as_completed(futures):
                    out = fut.result()
                    outcomes[out.index] = out
                    bar.update(futures[fut], out)
    finally:
        bar.close()

    names = list(ctrls)
    nan = {k: math.nan for k in METRIC_KEYS}
    metrics: dict[str, dict[str, dict[str, float]]] = {c: {} for c in names}
    traces: dict[str, dict[str, dict[str, np.ndarray]]] = {}
    failures: dict[str, dict[str, str]] = {}
    for job, out in zip(jobs, outcomes):
        assert out is not None
        metrics[job.controller_name][job.scenario.name] = dict(out.metrics) if out.metrics else dict(nan)
        if out.error:
            failures.setdefault(job.controller_name, {})[job.scenario.name] = out.error
        if out.traces is not None:
            traces.setdefault(job.scenario.name, {})[job.controller_name] = out.traces
    relative = {c: {s.name: relative_metrics(metrics[c][s.name], metrics[REFERENCE][s.name])
                    for s in suite.scenarios} for c in names}
    trans = _transmissibilities(suite, traces, env_info)
    return BenchmarkResult(
        suite=suite, controllers=tuple(names), controller_params={c: _controller_params(v) for c, v in ctrls.items()},
        env=env_info, metrics=metrics, relative_pct=relative, aggregates=aggregate(metrics, relative, suite.scenarios),
        transmissibility=trans, traces=traces, failures=failures, workers=workers,
        elapsed_s=time.perf_counter() - started)


def _transmissibilities(suite: Suite, traces: Mapping[str, Mapping[str, Mapping[str, np.ndarray]]],
                        env_info: Mapping[str, Any]) -> dict[str, dict[str, dict[str, np.ndarray]]]:
    """|a_s / z_r| and |dF_t / z_r| of every controller on every swept-sine scenario."""
    out: dict[str, dict[str, dict[str, np.ndarray]]] = {}
    fs = float(env_info["control_rate_hz"])
    f_static = float(env_info["static_tyre_force_n"])
    for sc in suite.scenarios:
        if sc.kind != "swept_sine" or sc.name not in traces:
            continue
        out[sc.name] = {}
        for c, tr in traces[sc.name].items():
            zr = tr["road_height_m"]
            acc = transmissibility(zr, tr["acc_sprung_mps2"], fs, sc.f_start_hz, sc.f_end_hz)
            tyre = transmissibility(zr, tr["tyre_force_n"] - f_static, fs, sc.f_start_hz, sc.f_end_hz)
            out[sc.name][c] = {"f_hz": acc["f_hz"], "acc_gain": acc["gain"], "acc_coherence": acc["coherence"],
                               "tyre_gain": tyre["gain"], "tyre_coherence": tyre["coherence"]}
    return out


# --------------------------------------------------------------------------- outputs
def _figure(width_in: float, height_in: float):
    """A pyplot-free figure on the Agg canvas (no global matplotlib state)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width_in, height_in), dpi=110, layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def _colours(n: int) -> list:
    from matplotlib import colormaps

    cmap = colormaps["tab10"]
    return [cmap(i % 10) for i in range(n)]


def plot_bars(result: BenchmarkResult, path: str | Path, split: str = "heldout") -> Path:
    """Grouped bars: the key metrics of each controller over ``split``, normalised to passive nominal."""
    split = split if split in result.aggregates else "all"
    agg = result.aggregates[split]
    labels = {m.key: m.label for m in METRICS}
    fig = _figure(11.0, 4.8)
    ax = fig.add_subplot()
    n_c = len(result.controllers)
    width = 0.8 / n_c
    x = np.arange(len(KEY_METRICS))
    for i, (c, colour) in enumerate(zip(result.controllers, _colours(n_c))):
        ratio = [1.0 + agg[c]["mean_relative_pct"][k] / 100.0 for k in KEY_METRICS]
        ax.bar(x - 0.4 + (i + 0.5) * width, ratio, width, label=c, color=colour)
    ax.axhline(1.0, color="k", lw=0.8)
    ax.set_xticks(x, [labels[k] for k in KEY_METRICS])
    ax.set_ylabel(f"relative to {REFERENCE} [-]")
    n = next(iter(agg.values()))["n_scenarios"]
    ax.set_title(f"suite {result.suite.name}, {split} split ({n} scenarios): mean of per-scenario ratios")
    ax.grid(axis="y", alpha=0.3)
    fig.legend(*ax.get_legend_handles_labels(), loc="outside lower center", ncol=min(n_c, 5), fontsize="small")
    path = Path(path)
    fig.savefig(path, format="png")
    return path


def plot_transmissibility(result: BenchmarkResult, scenario: str, path: str | Path) -> Path:
    """|a_s / z_r| and |dF_t / z_r| against frequency on log-log axes, the invariant frequency marked."""
    data = result.transmissibility[scenario]
    sc = result.suite[scenario]
    f_inv = result.env["invariant_frequency_hz"]
    fig = _figure(11.0, 5.2)
    axes = fig.subplots(1, 2)
    for c, colour in zip(result.controllers, _colours(len(result.controllers))):
        if c not in data:
            continue
        d = data[c]
        axes[0].loglog(d["f_hz"], d["acc_gain"], color=colour, label=c)
        axes[1].loglog(d["f_hz"], d["tyre_gain"] * 1e-3, color=colour, label=c)
    for ax, ylabel in zip(axes, ("|a_s / z_r| [(m/s²)/m]", "|ΔF_t / z_r| [kN/m]")):
        ax.axvline(f_inv, color="k", ls="--", lw=0.9)
        ax.text(f_inv, 0.98, f"√(k_t/m_u)/2π = {f_inv:.1f} Hz ", transform=ax.get_xaxis_transform(),
                fontsize="small", ha="right", va="top",
                bbox={"fc": "white", "ec": "none", "alpha": 0.8, "pad": 1.0})
        ax.set_xlabel("frequency [Hz]")
        ax.set_ylabel(ylabel)
        ax.grid(True, which="both", alpha=0.3)
    axes[0].set_title("sprung-mass acceleration")
    axes[1].set_title("dynamic tyre load")
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncol=min(len(labels), 5), fontsize="small")
    mode = sc.amplitude_mode or "displacement"
    fig.suptitle(f"{scenario}: swept sine {sc.f_start_hz:g}-{sc.f_end_hz:g} Hz, {sc.amplitude_m * 1e3:g} mm "
                 f"(constant {mode}), {sc.speed_mps:g} m/s; Welch H1, 1/6-octave bands")
    path = Path(path)
    fig.savefig(path, format="png")
    return path


def plot_hump(result: BenchmarkResult, scenario: str, path: str | Path) -> Path:
    """Body acceleration, dynamic tyre load, travel and valve position over a speed hump, per controller."""
    data = result.traces[scenario]
    sc = result.suite[scenario]
    f_static = result.env["static_tyre_force_n"]
    fig = _figure(10.0, 9.0)
    axes = fig.subplots(4, 1, sharex=True)
    for c, colour in zip(result.controllers, _colours(len(result.controllers))):
        if c not in data:
            continue
        d = data[c]
        t = d["time_s"]
        axes[0].plot(t, d["acc_sprung_mps2"], color=colour, lw=1.0, label=c)
        axes[1].plot(t, d["tyre_force_n"] / f_static - 1.0, color=colour, lw=1.0)
        axes[2].plot(t, d["travel_m"] * 1e3, color=colour, lw=1.0)
        axes[3].plot(t, d["valve_position"].mean(axis=1), color=colour, lw=1.0)
    for ax, ylabel in zip(axes, ("body acc. [m/s²]", "(F_t - F_static)/F_static [-]",
                                 "travel [mm] (+ extension)", "valve position [0 soft..1 firm]")):
        ax.axvspan(sc.event_start_s, sc.event_end_s, color="0.85", lw=0)
        ax.set_ylabel(ylabel)
        ax.grid(alpha=0.3)
    axes[3].set_xlabel("time [s] (grey: tyre on the hump)")
    axes[0].legend(ncol=3, fontsize="small")
    fig.suptitle(f"{scenario}: {sc.describe()}")
    path = Path(path)
    fig.savefig(path, format="png")
    return path


def write_results(result: BenchmarkResult, out_dir: str | Path, extra_files: Mapping[str, str] | None = None) -> list[Path]:
    """Write results.json, results.csv, summary.md, traces.npz, the PNG plots and ``extra_files``
    (file name -> text) into ``out_dir``; return the paths.

    The directory is written in a temporary directory beside it and then replaces ``out_dir``
    whole (:func:`shockenv._output.replace_dir`): an interrupted write leaves the previous
    results as they were, no stale file of an earlier run stays, and a second run writing the
    same directory at the same time is refused (``OutputBusy``).
    """
    from shockenv import _output

    final = Path(out_dir)
    with _output.replace_dir(final) as tmp:
        written = _write_into(result, tmp, extra_files or {})
    return [final / p.relative_to(tmp) for p in written]


def _write_into(result: BenchmarkResult, out: Path, extra_files: Mapping[str, str]) -> list[Path]:
    written: list[Path] = []

    path = out / "results.json"
    path.write_text(json.dumps(result.to_dict(), indent=1, allow_nan=False) + "\n", encoding="utf-8")
    written.append(path)

    path = out / "results.csv"
    rows = result.rows()
    with path.open("w", newline="", encoding="utf-8") as fh:
        writer = csv.DictWriter(fh, fieldnames=list(rows[0]))
        writer.writeheader()
        for row in rows:
            writer.writerow({k: (f"{v:.10g}" if isinstance(v, float) else v) for k, v in row.items()})
    written.append(path)

    path = out / "summary.md"
    path.write_text(result.summary_markdown(), encoding="utf-8")
    written.append(path)

    if result.traces:
        arrays = {f"{s}/{c}/{k}": v for s, per in result.traces.items() for c, tr in per.items() for k, v in tr.items()}
        path = out / "traces.npz"
        np.savez_compressed(path, **arrays)
        written.append(path)

    split = "heldout" if "heldout" in result.aggregates else "all"
    written.append(plot_bars(result, out / f"bars_{split}.png", split))
    for sc in result.scenarios:
        if sc.kind == "swept_sine" and sc.name in result.transmissibility:
            written.append(plot_transmissibility(result, sc.name, out / f"transmissibility_{sc.name}.png"))
        if sc.kind == "speed_hump" and sc.name in result.traces:
            written.append(plot_hump(result, sc.name, out / f"hump_{sc.name}.png"))
    for name, text in extra_files.items():
        if Path(name).name != name or name.startswith("."):
            raise ValueError(f"extra_files: {name!r} must be a plain file name")
        path = out / name
        path.write_text(text, encoding="utf-8")
        written.append(path)
    return written
