"""The controller benchmark: every controller on every scenario of a seeded suite, measured against
the passive Pareto front, with bootstrap confidence intervals over independent roads.

A *suite* (``configs/benchmark/*.yaml``, :mod:`.suite`) lists scenarios
(:class:`shockenv.scenario.Scenario`, the type the env's reset options and the training
evaluation use too), each in a split: ``tuning`` (fit gains, train), ``validation`` (every
choice) or ``test`` (reported only). :func:`run_benchmark` runs each controller on each
scenario (:mod:`.runner`: a process pool, or Ray), computes the metric set
:data:`shockenv.metrics.METRICS` of every episode (:mod:`.metrics`), sweeps fixed passive
valve settings on the ISO roads for the passive front (:mod:`.front`, cached), and reports each
controller's gain over that front at equal tyre load and at equal a_w, its travel, and its
changes vs ``passive_nominal``, all with 95 % intervals (:mod:`.stats`).
:func:`write_results` writes ``results.json``, ``results.csv``, ``summary.md``,
``traces.npz`` and the plots (:mod:`.report`, :mod:`.plots`).

>>> from shockenv.agents.benchmark import run_benchmark, write_results
>>> result = run_benchmark(["skyhook"], "ci", env_kwargs={"fidelity": "reduced"})  # doctest: +SKIP
>>> write_results(result, "benchmark_out")  # doctest: +SKIP

Every controller declares the signals it reads (``shockenv.agents.base``: the signals
contract); the rollout holds it to them, and the tables and plots label each row with them.
Everything is deterministic: the roads come from the scenarios' seeds, every reset is seeded,
each episode starts from a fresh copy of its controller, and the bootstrap is seeded, so the
same inputs give the same numbers whatever the engine, the number of workers or the order the
jobs finish in.
"""

from shockenv.metrics import METRIC_KEYS, METRICS, Metric
from shockenv.scenario import SPLITS, Scenario

from ..controllers import (AGENT_DIR, DEFAULT_CONTROLLERS, PASSIVE_SETTINGS, available_controllers,
                           controller_gains, make_controller)
from .front import FrontCache, FrontSpec, PassiveValves, default_cache_dir, interpolate, pareto_front
from .lineup import REFERENCE, is_import_path, load_controller, load_gains, resolve_controllers
from .metrics import KEY_METRICS, aggregate, episode_metrics, relative_metrics, relative_pct, transmissibility
from .plots import plot_bars, plot_class_gains, plot_hump, plot_pareto, plot_transmissibility
from .report import write_results
from .result import BenchmarkResult, run_benchmark
from .runner import ENGINES
from .stats import Estimate, mean_ci, resample_ci
from .suite import DEFAULT_SUITE, SUITE_DIR, Suite, load_suite

__all__ = [
    "AGENT_DIR", "DEFAULT_CONTROLLERS", "DEFAULT_SUITE", "ENGINES", "KEY_METRICS", "METRIC_KEYS", "METRICS",
    "PASSIVE_SETTINGS", "REFERENCE", "SPLITS", "SUITE_DIR", "BenchmarkResult", "Estimate", "FrontCache", "FrontSpec",
    "Metric", "PassiveValves", "Scenario", "Suite", "aggregate", "available_controllers", "controller_gains",
    "default_cache_dir", "episode_metrics", "interpolate", "is_import_path", "load_controller", "load_gains",
    "load_suite", "make_controller", "mean_ci", "pareto_front", "plot_bars", "plot_class_gains", "plot_hump",
    "plot_pareto", "plot_transmissibility", "relative_metrics", "relative_pct", "resample_ci", "resolve_controllers",
    "run_benchmark", "transmissibility", "write_results",
]
