"""``run_benchmark``: every controller on every scenario, the passive front, the gains and their intervals."""

from __future__ import annotations

import math
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from shockenv.metrics import METRIC_KEYS
from shockenv.scenario import SPLITS, Scenario

from . import stats
from .front import FRONT_KEYS, FrontCache, FrontSpec, Plane, front_gains
from .law_front import LawFrontSpec, law_front_specs
from .lineup import REFERENCE, controller_params, controller_signals, resolve_controllers
from .metrics import KEY_METRICS, aggregate, relative_metrics, transmissibility
from .runner import Job, env_summary, run_jobs
from .suite import Suite, load_suite

#: ISO 8608 classes, for the per-class gains
ISO_CLASSES = ("A", "B", "C", "D", "E", "F", "G", "H")


@dataclass
class BenchmarkResult:
    """Everything a benchmark run produced; nested dicts are keyed controller, then scenario.

    ``metrics[c][s][key]`` (see :data:`METRICS`), ``relative_pct[c][s][key]`` (vs
    passive nominal, %; NaN where undefined), ``aggregates[split][c]`` (see
    :func:`aggregate`), ``vs_reference[split][c][key]`` (mean per-scenario change vs passive
    nominal with its interval, :class:`.stats.Estimate` dicts), ``front[split]`` (the passive
    front on the split's ISO roads, :meth:`.front.Plane.to_dict`), ``front_gains[split][c]``
    (:func:`.front.front_gains`), ``class_gains[split][class][c]`` (the same on one ISO class),
    ``signals[c]``, ``transmissibility[s][c]``, ``traces[s][c]``, ``failures[c][s]``;
    ``law_fronts[split][law]`` (a law's own front on the split's ISO roads, :mod:`.law_front`: its
    plane and ``gains[c]``, every controller's gains against it), from ``law_front_metrics[law][p][s]``
    and ``law_front_settings[law][p]``;
    ``bootstrap``: the seed and resample count of every interval (a later statistic on the same
    result, such as a family of training seeds, must draw the same resamples to be paired).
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
    signals: dict[str, dict[str, Any]] = field(default_factory=dict)
    vs_reference: dict[str, dict[str, dict[str, dict[str, Any]]]] = field(default_factory=dict)
    front: dict[str, dict[str, Any]] = field(default_factory=dict)
    front_gains: dict[str, dict[str, dict[str, Any]]] = field(default_factory=dict)
    class_gains: dict[str, dict[str, dict[str, dict[str, Any]]]] = field(default_factory=dict)
    front_metrics: dict[str, dict[str, dict[str, float]]] = field(default_factory=dict, repr=False)
    front_settings: dict[str, dict[str, Any]] = field(default_factory=dict)
    front_note: str = ""
    engine: str = "pool"
    cache_path: str | None = None
    law_fronts: dict[str, dict[str, dict[str, Any]]] = field(default_factory=dict)
    law_front_metrics: dict[str, dict[str, dict[str, dict[str, float]]]] = field(default_factory=dict, repr=False)
    law_front_settings: dict[str, dict[str, dict[str, Any]]] = field(default_factory=dict)
    bootstrap: dict[str, int] = field(default_factory=lambda: {"seed": stats.SEED, "n_resamples": stats.N_RESAMPLES})

    @property
    def scenarios(self) -> tuple[Scenario, ...]:
        return self.suite.scenarios

    @property
    def splits(self) -> tuple[str, ...]:
        return tuple(s for s in SPLITS if s in self.aggregates)

    def report_split(self) -> str:
        """The split the headline tables come from: ``test`` if run, else the last one run."""
        return "test" if "test" in self.aggregates else (self.splits[-1] if self.splits else "all")

    def rows(self) -> list[dict[str, Any]]:
        from .report import rows

        return rows(self)

    def to_dict(self) -> dict[str, Any]:
        from .report import to_dict

        return to_dict(self)

    def summary_markdown(self) -> str:
        from .report import summary_markdown

        return summary_markdown(self)


def _vs_reference(relative: Mapping[str, Mapping[str, Mapping[str, float]]], scenarios: Sequence[Scenario],
                  names: Sequence[str]) -> dict[str, dict[str, dict[str, dict[str, Any]]]]:
    out: dict[str, dict[str, dict[str, dict[str, Any]]]] = {}
    for split in SPLITS:
        group = [s.name for s in scenarios if s.split == split]
        if not group:
            continue
        iso = [s.name for s in scenarios if s.split == split and s.kind == "iso8608"]
        out[split] = {}
        for c in names:
            out[split][c] = {k: stats.mean_ci([relative[c][s][k] for s in group]).as_dict() for k in KEY_METRICS}
            if iso:
                out[split][c]["iso"] = {k: stats.mean_ci([relative[c][s][k] for s in iso]).as_dict()
                                        for k in ("wk_rms_mps2", "tyre_load_rms_rel", "travel_peak_m")}
    return out


def run_benchmark(controllers: Sequence[str] | Mapping[str, Any] | None, suite: Suite | str | Path,
                  env_kwargs: Mapping[str, Any] | None = None, workers: int = 2, progress: bool = True, *,
                  agents_dir: str | Path | None = None, front: FrontSpec | bool | None = True,
                  cache_dir: str | Path | None = None, use_cache: bool = True, engine: str = "pool",
                  address: str | None = None, gains: Mapping[str, Mapping[str, Any]] | None = None,
                  seed: int = stats.SEED, n_resamples: int = stats.N_RESAMPLES,
                  law_fronts: Sequence[str | LawFrontSpec] | None = None) -> BenchmarkResult:
    """Run every controller on every scenario of ``suite``, and the passive front on its ISO roads.

    Parameters
    ----------
    controllers : list of str or dict
        Names, import paths ``package.module:Attribute`` or a mapping (see
        :func:`.lineup.resolve_controllers`); None: ``DEFAULT_CONTROLLERS``. ``passive_nominal``
        is added if missing: it is the reference of every relative metric.
    suite : Suite, str or Path
        A suite, its name in ``configs/benchmark/`` or a YAML path (see :func:`.suite.load_suite`).
    env_kwargs : dict, optional
        Keyword arguments of ``MonoShockEnv`` (e.g. ``fidelity``); ``episode_duration_s`` is set
        to the longest scenario (a given value must cover it).
    workers : int
        Processes (``engine="pool"``; 1 runs in this process) or Ray actors. A script that calls
        this with ``workers > 1`` needs the ``if __name__ == "__main__":`` guard (spawn pool).
    progress : bool
        A progress bar (tqdm) or one line per episode on stderr.
    agents_dir : path, optional
        Where controller gain files live (default ``configs/agents/``).
    front : FrontSpec, bool or None
        The passive settings of the front (True: :class:`.front.FrontSpec` defaults, 11-point
        firmness sweep and a 5 x 5 blow-off x bleed grid); False or None: no front.
    cache_dir, use_cache
        Where the front's per-road metrics are cached (default: the user cache directory,
        :func:`.front.default_cache_dir`); ``use_cache=False`` neither reads nor writes it.
    engine, address
        ``pool`` or ``ray`` (see :mod:`.runner`); ``address`` of a Ray cluster.
    gains : dict, optional
        Per controller name or import path, keyword arguments (see ``resolve_controllers``).
    seed, n_resamples
        Of every bootstrap interval.
    law_fronts : list of str or LawFrontSpec, optional
        Laws whose own front (the law at a grid of its gains, :mod:`.law_front`) every controller
        is also measured against, on the ISO roads; needs the passive front (its plane's roads).
    """
    if not (isinstance(workers, int) and workers >= 1):
        raise ValueError(f"workers = {workers!r}: must be an integer >= 1")
    started = time.perf_counter()
    suite = load_suite(suite)
    ctrls = resolve_controllers(controllers, agents_dir, gains=gains)
    kwargs = dict(env_kwargs or {})
    longest = suite.max_duration_s
    if kwargs.get("episode_duration_s") is not None and kwargs["episode_duration_s"] < longest - 1e-9:
        raise ValueError(f"env_kwargs episode_duration_s = {kwargs['episode_duration_s']!r} is shorter than "
                         f"the longest scenario ({longest:g} s)")
    kwargs.setdefault("episode_duration_s", longest)
    kwargs["episode_duration_s"] = max(float(kwargs["episode_duration_s"]), longest)
    env_info = env_summary(kwargs)
    spec = FrontSpec() if front is True else (front or None)
    iso = [s for s in suite.scenarios if s.kind == "iso8608"]
    laws = law_front_specs(law_fronts)
    if laws and spec is None:
        raise ValueError(f"law_fronts = {[s.law for s in laws]!r}: a law's front needs the passive front (front=True)")
    law_settings = {s.law: s.settings(agents_dir) for s in laws} if iso else {}

    # ---- the passive settings of the front: cached per road, run where missing
    settings: dict[str, tuple[Any, dict[str, Any]]] = {}
    note = ""
    cache = None
    if spec is not None and iso:
        settings = spec.settings(env_info["action_mode"])
        if spec.grid_points and env_info["action_mode"] != "both":
            note = (f"blow-off x bleed grid skipped: action mode {env_info['action_mode']!r} drives one valve "
                    f"(the front is the firmness sweep only)")
        if use_cache:
            cache = FrontCache(env_info["config"], cache_dir)
    front_metrics: dict[str, dict[str, dict[str, float]]] = {p: {} for p in settings}
    jobs: list[Job] = []
    for name, ctrl in ctrls.items():
        for sc in suite.scenarios:
            jobs.append(Job(len(jobs), name, ctrl, sc))
    n_lineup = len(jobs)
    for p, (ctrl, _) in settings.items():
        for sc in iso:
            hit = cache.get(sc, p) if cache is not None else None
            if hit is not None:
                front_metrics[p][sc.name] = hit
            else:
                jobs.append(Job(len(jobs), p, ctrl, sc, traces=False))
    n_front = len(jobs)
    law_jobs: list[tuple[str, str]] = []  # (law, setting) of each job after n_front
    law_metrics: dict[str, dict[str, dict[str, dict[str, float]]]] = {
        law: {p: {} for p in per} for law, per in law_settings.items()}
    for law, per in law_settings.items():
        for p, (ctrl, _) in per.items():
            for sc in iso:
                jobs.append(Job(len(jobs), p, ctrl, sc, traces=False))
                law_jobs.append((law, p))
    outcomes = run_jobs(jobs, kwargs, workers=workers, engine=engine, address=address, progress=progress)

    names = list(ctrls)
    nan = {k: math.nan for k in METRIC_KEYS}
    metrics: dict[str, dict[str, dict[str, float]]] = {c: {} for c in names}
    traces: dict[str, dict[str, dict[str, np.ndarray]]] = {}
    failures: dict[str, dict[str, str]] = {}
    for job, out in zip(jobs, outcomes):
        m = dict(out.metrics) if out.metrics else dict(nan)
        if job.index < n_lineup:
            metrics[job.controller_name][job.scenario.name] = m
            if out.traces is not None:
                traces.setdefault(job.scenario.name, {})[job.controller_name] = out.traces
        elif job.index >= n_front:
            law, p = law_jobs[job.index - n_front]
            law_metrics[law][p][job.scenario.name] = {k: m[k] for k in FRONT_KEYS}
        else:  # the cache's metric set, whether run now or read from it
            front_metrics[job.controller_name][job.scenario.name] = {k: m[k] for k in FRONT_KEYS}
            if cache is not None and out.metrics:
                cache.put(job.scenario, job.controller_name, m)
        if out.error:
            failures.setdefault(job.controller_name, {})[job.scenario.name] = out.error
    if cache is not None:
        cache.save()
    relative = {c: {s.name: relative_metrics(metrics[c][s.name], metrics[REFERENCE][s.name])
                    for s in suite.scenarios} for c in names}

    result = BenchmarkResult(
        suite=suite, controllers=tuple(names), controller_params={c: controller_params(v) for c, v in ctrls.items()},
        env=env_info, metrics=metrics, relative_pct=relative, aggregates=aggregate(metrics, relative, suite.scenarios),
        transmissibility=_transmissibilities(suite, traces, env_info), traces=traces, failures=failures,
        workers=workers, elapsed_s=0.0, signals={c: controller_signals(v) for c, v in ctrls.items()},
        vs_reference=_vs_reference(relative, suite.scenarios, names), front_metrics=front_metrics,
        front_settings={p: d for p, (_, d) in settings.items()}, front_note=note, engine=engine,
        cache_path=None if cache is None else str(cache.path),
        bootstrap={"seed": seed, "n_resamples": n_resamples}, law_front_metrics=law_metrics,
        law_front_settings={law: {p: d for p, (_, d) in per.items()} for law, per in law_settings.items()})
    if settings:
        _front_results(result)
    result.elapsed_s = time.perf_counter() - started
    return result


def _front_results(result: BenchmarkResult) -> None:
    """The front and the gains per split, and per ISO class within each split, on the result's
    bootstrap (``result.bootstrap``: seed and resample count)."""
    seed, n_resamples = result.bootstrap["seed"], result.bootstrap["n_resamples"]
    fm = {**result.front_metrics, REFERENCE: result.metrics[REFERENCE]}
    ref = result.metrics[REFERENCE]
    for split in SPLITS:
        iso = [s for s in result.scenarios if s.split == split and s.kind == "iso8608"]
        ok = [s.name for s in iso if all(math.isfinite(fm[p][s.name]["wk_rms_mps2"]) for p in fm)
              and all(math.isfinite(result.metrics[c][s.name]["wk_rms_mps2"]) for c in result.controllers)]
        if not ok:
            continue
        plane = Plane.build(fm, ref, ok)
        result.front[split] = {**plane.to_dict(), "settings_spec": result.front_settings}
        ctrl = {c: plane.normalise(result.metrics[c], ref) for c in result.controllers}
        result.front_gains[split] = front_gains(plane, ctrl, seed=seed, n_resamples=n_resamples)
        for law in result.law_front_metrics:
            law_plane = law_front_plane(result, law, ok)
            if law_plane is not None:
                result.law_fronts.setdefault(split, {})[law] = {
                    **law_plane.to_dict(), "gains": front_gains(law_plane, ctrl, seed=seed, n_resamples=n_resamples)}
        result.class_gains[split] = {}
        for cls in ISO_CLASSES:
            sub = [s.name for s in iso if s.road_class == cls and s.name in ok]
            if len(sub) < 2:
                continue
            p_cls = Plane.build(fm, ref, sub)
            g = front_gains(p_cls, {c: p_cls.normalise(result.metrics[c], ref) for c in result.controllers},
                            seed=seed, n_resamples=n_resamples)
            result.class_gains[split][cls] = {c: {"n": len(sub), "aw_gain_pts": _brief(v["aw_gain_pts"]),
                                                  "tyre_gain_pts": _brief(v["tyre_gain_pts"])} for c, v in g.items()}


def law_front_plane(result: BenchmarkResult, law: str, scenarios: Sequence[str]) -> Plane | None:
    """The plane of ``law``'s settings on ``scenarios`` (normalised by passive nominal), without the
    settings that failed on one of them (their failures are in ``result.failures``); None if none is left."""
    per = result.law_front_metrics[law]
    fine = {p: m for p, m in per.items() if all(math.isfinite(m[s]["wk_rms_mps2"]) for s in scenarios)}
    if not fine:
        return None
    return Plane.build(fine, result.metrics[REFERENCE], scenarios)


def _brief(gain: Mapping[str, Any]) -> dict[str, Any]:
    return {k: gain[k] for k in ("mean", "ci_lo", "ci_hi", "n", "excludes_zero", "flag")}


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


__all__ = ["BenchmarkResult", "run_benchmark"]
