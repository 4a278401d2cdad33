"""Train PPO or SAC on MonoShock-v0 with Ray RLlib (new API stack): ``shockenv train --engine rllib``.

    shockenv train --engine rllib --algo ppo                          # configs/train/rllib_ppo.yaml, local Ray
    shockenv train --engine rllib --algo sac --iterations 50 --set env_runners.num_env_runners=2
    shockenv train --engine rllib --algo ppo --address auto           # join an existing Ray cluster
    shockenv train --engine rllib --algo ppo --tune                   # Ray Tune sweep (the config's tune block)

The config (``--config``, default ``configs/train/rllib_<algo>.yaml``) is described in
``agents/rllib/config.py``; ``--set dotted.key=value`` changes it. Without ``--address`` a
local Ray instance is started with the machine's CPUs (``run.num_cpus``); with it, the run
joins that cluster (every node needs shockenv and the rllib extra installed). The run
directory ``<out>/rllib_<algo>_<YYYYmmdd-HHMMSS>_s<seed>/`` receives ``config.yaml``,
``rllib_run.json``, ``checkpoint/`` (``Algorithm.save_to_path``), ``learning_curve.csv`` and
``learning_curve.png`` (episode return against env steps; env steps/s and wall-clock per
iteration); with ``--tune`` also ``tune/`` (Tune's trial folders) and ``tune_results.csv`` /
``tune_results.md`` (one row per trial), the best trial's checkpoint and curve being the run's.
``shockenv evaluate <run_dir>`` benchmarks the result.
"""

from __future__ import annotations

import shockenv  # noqa: F401  (first: sets OMP_WAIT_POLICY before torch loads its OpenMP runtime)

import argparse
import csv
import json
import math
import os
import shutil
import sys
import time
from datetime import datetime
from pathlib import Path
from typing import Any, Sequence

import yaml

from shockenv.config import to_mapping

from .config import ALGOS, ENV_ID, RLlibConfig, _algo_config_class, load_rllib_config
from .policy import CHECKPOINT_DIR, CONFIG_FILE, MODULE_PATH, RUN_FILE

__all__ = ["CURVE_COLUMNS", "build_algorithm_config", "main", "plot_learning_curve", "run", "run_tune"]

#: learning_curve.csv: one row per iteration
CURVE_COLUMNS = ("iteration", "env_steps", "wall_clock_s", "iteration_s", "env_steps_per_s", "episode_return_mean",
                 "episodes")


# --------------------------------------------------------------------------- RLlib config
def build_algorithm_config(config: RLlibConfig):
    """The RLlib ``AlgorithmConfig`` of ``config`` (new API stack, env ``shockenv:MonoShock-v0``
    built by each env runner from the resolved ``EnvConfig``)."""
    from ray.rllib.core.rl_module.default_model_config import DefaultModelConfig

    er, m = config.env_runners, config.model
    env_mapping = to_mapping(config.env_config())
    algo_config = (
        _algo_config_class(config.algo)()
        .environment(ENV_ID, env_config={"config": env_mapping})
        .env_runners(num_env_runners=er.num_env_runners, num_envs_per_env_runner=er.num_envs_per_env_runner,
                     gym_env_vectorize_mode=er.vectorize, num_cpus_per_env_runner=er.num_cpus_per_env_runner,
                     rollout_fragment_length="auto" if er.rollout_fragment_length is None
                     else er.rollout_fragment_length)
        .rl_module(model_config=DefaultModelConfig(fcnet_hiddens=list(m.fcnet_hiddens),
                                                   fcnet_activation=m.fcnet_activation,
                                                   vf_share_layers=m.vf_share_layers))
        .debugging(seed=config.seed)
    )
    try:
        algo_config = algo_config.training(**config.training)
    except (TypeError, ValueError) as exc:
        from shockenv.config import ConfigError

        raise ConfigError(f"training: {exc}") from None
    return algo_config


def _runtime_env(config: RLlibConfig) -> dict[str, Any]:
    """Environment of the Ray workers: one numba thread each (unless asked), passive OpenMP waits."""
    return {"env_vars": {"NUMBA_NUM_THREADS": str(config.run.numba_threads), "OMP_WAIT_POLICY": "PASSIVE"}}


def _init_ray(config: RLlibConfig, address: str | None) -> bool:
    """Start (or join) Ray; True if this call started it (and so shuts it down)."""
    import ray

    if ray.is_initialized():
        return False
    kw: dict[str, Any] = {"include_dashboard": False, "log_to_driver": False, "runtime_env": _runtime_env(config)}
    if address:
        ray.init(address=address, **kw)
    else:
        ray.init(num_cpus=config.run.num_cpus or os.cpu_count() or 1, **kw)
    return True


def _set_threads(config: RLlibConfig) -> None:
    import numba
    import torch

    numba.set_num_threads(max(1, min(config.run.numba_threads, numba.config.NUMBA_NUM_THREADS)))
    torch.set_num_threads(config.run.torch_threads)


# --------------------------------------------------------------------------- run directory
def _run_dir(out: Path, config: RLlibConfig, name: str | None) -> tuple[Path, Path]:
    """The final run directory and the hidden ``.<name>.partial`` one it is written in."""
    stem = name or f"rllib_{config.algo}_{datetime.now():%Y%m%d-%H%M%S}_s{config.seed}"
    out.mkdir(parents=True, exist_ok=True)
    path, k = out / stem, 1
    while True:
        partial = out / f".{path.name}.partial"
        if not path.exists():
            try:
                partial.mkdir()
                return path, partial
            except FileExistsError:
                pass
        k += 1
        path = out / f"{stem}_{k}"


def write_config(run_dir: Path, config: RLlibConfig) -> Path:
    path = run_dir / CONFIG_FILE
    with path.open("w", encoding="utf-8") as fh:
        fh.write(f"# resolved RLlib training configuration, written by shockenv train --engine rllib on "
                 f"{datetime.now():%Y-%m-%d %H:%M}\n")
        yaml.safe_dump({"rllib": config.to_mapping(), "env": to_mapping(config.env_config())}, fh, sort_keys=False)
    return path


def _number(x: Any) -> float:
    try:
        v = float(x)
    except (TypeError, ValueError):
        return math.nan
    return v


def curve_row(result: dict[str, Any], wall_clock_s: float, iteration_s: float, prev_steps: float) -> dict[str, float]:
    """One learning-curve row from an ``Algorithm.train()`` result. ``env_steps_per_s``: the
    iteration's new env steps over its wall time, sampling and learning together (RLlib's own
    timers are moving averages; scripts/bench_rllib_scaling.py times sampling alone)."""
    runners = result.get("env_runners", {})
    steps = _number(result.get("num_env_steps_sampled_lifetime"))
    return {"iteration": int(result["training_iteration"]), "env_steps": steps, "wall_clock_s": wall_clock_s,
            "iteration_s": iteration_s,
            "env_steps_per_s": (steps - prev_steps) / iteration_s if iteration_s > 0 else math.nan,
            "episode_return_mean": _number(runners.get("episode_return_mean")),
            "episodes": _number(runners.get("num_episodes_lifetime"))}


def write_curve(rows: Sequence[dict[str, float]], path: Path) -> Path:
    with path.open("w", encoding="utf-8", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=CURVE_COLUMNS)
        w.writeheader()
        for r in rows:
            w.writerow({k: (f"{r[k]:.6g}" if isinstance(r[k], float) else r[k]) for k in CURVE_COLUMNS})
    return path


def read_curve(path: Path) -> dict[str, list[float]]:
    with path.open(encoding="utf-8") as fh:
        rows = list(csv.DictReader(fh))
    return {k: [float(r[k]) if r[k] not in ("", None) else math.nan for r in rows] for k in CURVE_COLUMNS}


def plot_learning_curve(curve_csv: Path, path: Path, title: str) -> Path:
    """Top: mean episode return (RLlib's smoothing window) against env steps. Bottom: env steps/s
    per iteration (sampling and learning) against wall-clock, the total time in the legend."""
    import numpy as np
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    c = {k: np.asarray(v, dtype=float) for k, v in read_curve(curve_csv).items()}
    fig = Figure(figsize=(9.0, 7.0), dpi=110, layout="constrained")
    FigureCanvasAgg(fig)
    top, bottom = fig.subplots(2, 1)
    ok = np.isfinite(c["episode_return_mean"])  # NaN in iterations where no episode ended
    top.plot(c["env_steps"][ok], c["episode_return_mean"][ok], "o-", ms=3, color="C0",
             label="episode return (mean of the episodes ended in the iteration)")
    top.set_xlabel("env steps")
    top.set_ylabel("episode return")
    top.set_title(f"{title}: learning curve")
    top.grid(alpha=0.3)
    top.legend(fontsize="small")
    total = c["wall_clock_s"][-1] if c["wall_clock_s"].size else math.nan
    bottom.plot(c["wall_clock_s"], c["env_steps_per_s"], "o-", ms=3, color="C2",
                label=f"per iteration, sampling + learning ({total:.0f} s wall-clock in all)")
    bottom.set_xlabel("wall-clock [s]")
    bottom.set_ylabel("env steps / s")
    bottom.grid(alpha=0.3)
    bottom.legend(fontsize="small")
    fig.savefig(path, format="png")
    return path


def _record(config: RLlibConfig, algo_config: Any, rows: Sequence[dict[str, float]], *, address: str | None,
            elapsed_s: float, interrupted: bool, extra: dict[str, Any] | None = None) -> dict[str, Any]:
    import gymnasium
    import ray

    last = rows[-1] if rows else {}
    return {"engine": "rllib", "algo": config.algo, "module": f"{CHECKPOINT_DIR}/{MODULE_PATH}",
            "normalize_actions": bool(algo_config.normalize_actions), "clip_actions": bool(algo_config.clip_actions),
            "ray": ray.__version__, "gymnasium": gymnasium.__version__, "address": address or "local",
            "iterations": int(last.get("iteration", 0)), "env_steps": last.get("env_steps"),
            "elapsed_s": round(elapsed_s, 2),
            "env_steps_per_s": round(last["env_steps"] / elapsed_s, 1) if rows and elapsed_s > 0 else None,
            "interrupted": interrupted, **(extra or {})}


def _finish(run_dir: Path, final_dir: Path, config: RLlibConfig, rows: Sequence[dict[str, float]],
            record: dict[str, Any]) -> Path:
    write_curve(rows, run_dir / "learning_curve.csv")
    plot_learning_curve(run_dir / "learning_curve.csv", run_dir / "learning_curve.png", final_dir.name)
    (run_dir / RUN_FILE).write_text(json.dumps(record, indent=1) + "\n", encoding="utf-8")
    os.replace(run_dir, final_dir)  # a run directory is complete or absent
    return final_dir


# --------------------------------------------------------------------------- one run
def run(config: RLlibConfig, out: str | Path = "runs", *, name: str | None = None, address: str | None = None,
        progress_bar: bool | None = None) -> Path:
    """Train ``config`` for ``config.iterations`` iterations into a new run directory; return it."""
    from tqdm.auto import tqdm

    _set_threads(config)
    final_dir, run_dir = _run_dir(Path(out), config, name)
    write_config(run_dir, config)
    algo_config = build_algorithm_config(config)
    started_ray = _init_ray(config, address)
    try:
        algo = algo_config.build_algo()
        rows: list[dict[str, float]] = []
        interrupted = False
        show = config.run.progress_bar if progress_bar is None else progress_bar
        started = time.perf_counter()
        bar = tqdm(total=config.iterations, desc=f"rllib {config.algo}", unit="it", disable=not show)
        try:
            for i in range(config.iterations):
                t0 = time.perf_counter()
                result = algo.train()
                now = time.perf_counter()
                rows.append(curve_row(result, now - started, now - t0, rows[-1]["env_steps"] if rows else 0.0))
                r = rows[-1]
                bar.set_postfix(steps=int(r["env_steps"]), steps_per_s=f"{r['env_steps_per_s']:.0f}",
                                ret=f"{r['episode_return_mean']:.3g}")
                bar.update(1)
                every = config.run.checkpoint_every
                if every and (i + 1) % every == 0 and i + 1 < config.iterations:
                    algo.save_to_path(str((run_dir / "checkpoints" / f"iter_{i + 1:05d}").resolve()))
        except KeyboardInterrupt:
            interrupted = True
            print(f"\ninterrupted after {len(rows)} iterations; saving", file=sys.stderr)
        finally:
            bar.close()
        elapsed = time.perf_counter() - started
        algo.save_to_path(str((run_dir / CHECKPOINT_DIR).resolve()))
        algo.stop()
    finally:
        if started_ray:
            import ray

            ray.shutdown()
    record = _record(config, algo_config, rows, address=address, elapsed_s=elapsed, interrupted=interrupted)
    return _finish(run_dir, final_dir, config, rows, record)


# --------------------------------------------------------------------------- Tune sweep
def _trial_label(params: dict[str, Any]) -> str:
    return ", ".join(f"{k}={v}" for k, v in params.items())


def run_tune(config: RLlibConfig, out: str | Path = "runs", *, name: str | None = None, address: str | None = None,
             progress_bar: bool | None = None) -> Path:
    """A Ray Tune grid over ``config.tune.seeds`` and ``config.tune.grid``; the run directory gets
    every trial's final figures (``tune_results.csv`` / ``.md``) and the best trial's checkpoint,
    learning curve and resolved config (its seed and grid values written into ``config.yaml``)."""
    from dataclasses import replace

    from ray import tune
    from tqdm.auto import tqdm

    ts = config.tune
    iterations = ts.iterations or config.iterations
    _set_threads(config)
    final_dir, run_dir = _run_dir(Path(out), config, name or f"rllib_{config.algo}_tune_{datetime.now():%Y%m%d-%H%M%S}")
    algo_config = build_algorithm_config(config)
    param_space = algo_config.copy(copy_frozen=False)
    param_space.debugging(seed=tune.grid_search(list(ts.seeds)))
    if ts.grid:
        param_space.training(**{k: tune.grid_search(list(v)) for k, v in ts.grid.items()})
    show = config.run.progress_bar if progress_bar is None else progress_bar

    class _Progress(tune.Callback):
        def __init__(self) -> None:
            self.bar = tqdm(total=ts.n_trials * iterations, desc=f"tune rllib {config.algo} ({ts.n_trials} trials)",
                            unit="it", disable=not show)

        def on_trial_result(self, iteration, trials, trial, result, **info):
            self.bar.update(1)

        def on_experiment_end(self, trials, **info):
            self.bar.close()

    started_ray = _init_ray(config, address)
    started = time.perf_counter()
    try:
        tuner = tune.Tuner(
            config.algo.upper(), param_space=param_space,
            tune_config=tune.TuneConfig(max_concurrent_trials=ts.max_concurrent_trials),
            run_config=tune.RunConfig(name="tune", storage_path=str(run_dir.resolve()), verbose=0,
                                      stop={"training_iteration": iterations}, callbacks=[_Progress()],
                                      checkpoint_config=tune.CheckpointConfig(checkpoint_at_end=True)))
        grid = tuner.fit()
    finally:
        if started_ray:
            import ray

            ray.shutdown()
    elapsed = time.perf_counter() - started

    trials = []
    for res in grid:
        history = _trial_history(res)
        if res.error is not None or not history:
            trials.append({"error": str(res.error)[:200], "params": {}, "result": res, "history": []})
            continue
        cfg = res.config
        params = {"seed": cfg.get("seed")} | {k: cfg.get(k) for k in ts.grid}
        trials.append({"error": None, "params": params, "result": res, "history": history})
    ok = [t for t in trials if t["error"] is None]
    if not ok:
        raise RuntimeError(f"every Tune trial failed: {[t['error'] for t in trials]}")

    def final(t, key):
        """The last finite value of ``key`` in the trial's history (RLlib reports episode
        returns only in iterations where episodes end: NaN in between)."""
        for row in reversed(t["history"]):
            node: Any = row
            for part in key.split("/"):
                node = node.get(part, {}) if isinstance(node, dict) else {}
            v = _number(node) if not isinstance(node, dict) else math.nan
            if math.isfinite(v):
                return v
        return math.nan

    sign = 1.0 if ts.mode == "max" else -1.0
    scored = [t for t in ok if math.isfinite(final(t, ts.metric))]
    if not scored:
        raise RuntimeError(f"no Tune trial reported {ts.metric!r}")
    best = max(scored, key=lambda t: sign * final(t, ts.metric))

    # the table: one row per trial
    columns = ["trial", *best["params"], ts.metric, "env_steps", "time_s", "env_steps_per_s", "best"]
    table = []
    for i, t in enumerate(trials):
        if t["error"] is not None:
            table.append({"trial": i, "error": t["error"]})
            continue
        m = t["history"][-1]
        steps, secs = _number(m.get("num_env_steps_sampled_lifetime")), _number(m.get("time_total_s"))
        table.append({"trial": i, **t["params"], ts.metric: final(t, ts.metric), "env_steps": steps, "time_s": secs,
                      "env_steps_per_s": steps / secs if secs > 0 else math.nan, "best": t is best})
    with (run_dir / "tune_results.csv").open("w", encoding="utf-8", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=[*columns, "error"], extrasaction="ignore")
        w.writeheader()
        w.writerows(table)
    md = _tune_markdown(table, columns, ts.metric, iterations, elapsed)
    (run_dir / "tune_results.md").write_text(md, encoding="utf-8")

    # the best trial becomes the run: its checkpoint, curve and config
    chosen = replace(config, seed=int(best["params"]["seed"]),
                     training={**config.training, **{k: best["params"][k] for k in ts.grid}})
    write_config(run_dir, chosen)
    shutil.copytree(best["result"].checkpoint.path, run_dir / CHECKPOINT_DIR)
    rows, prev = [], 0.0
    for r in best["history"]:
        rows.append(curve_row(r, _number(r.get("time_total_s")), _number(r.get("time_this_iter_s")), prev))
        prev = rows[-1]["env_steps"]
    record = _record(chosen, algo_config, rows, address=address, elapsed_s=rows[-1]["wall_clock_s"] if rows else 0.0,
                     interrupted=False,  # elapsed_s, env_steps_per_s: the best trial's
                     extra={"tune": {"trials": len(trials), "failed": len(trials) - len(ok), "metric": ts.metric,
                                     "mode": ts.mode, "best": best["params"], "iterations": iterations,
                                     "sweep_elapsed_s": round(elapsed, 2)}})
    out_dir = _finish(run_dir, final_dir, chosen, rows, record)
    print(md, end="")
    return out_dir


def _trial_history(res: Any) -> list[dict[str, Any]]:
    """Every iteration's full (nested) result of a Tune trial, from its ``result.json`` (Tune's
    progress.csv keeps only the columns of the first iteration)."""
    path = Path(res.path) / "result.json"
    if not path.is_file():
        return []
    return [json.loads(line) for line in path.read_text(encoding="utf-8").splitlines() if line.strip()]


def _tune_markdown(table: Sequence[dict[str, Any]], columns: Sequence[str], metric: str, iterations: int,
                   elapsed: float) -> str:
    def cell(v: Any) -> str:
        if isinstance(v, bool):
            return "**best**" if v else ""
        if isinstance(v, float):
            return f"{v:.4g}"
        return str(v)

    lines = [f"# Ray Tune sweep: {len(table)} trials x {iterations} iterations ({elapsed:.0f} s wall-clock)", "",
             f"Chosen by `{metric}`, its last reported value (training roads: no held-out data).", "",
             "| " + " | ".join(columns) + " |", "|" + "---|" * len(columns)]
    for row in table:
        if "error" in row:
            lines.append(f"| {row['trial']} | failed: {row['error']} |")
        else:
            lines.append("| " + " | ".join(cell(row.get(c)) for c in columns) + " |")
    return "\n".join(lines) + "\n"


# --------------------------------------------------------------------------- command line
def build_parser() -> argparse.ArgumentParser:
    from shockenv.cli import _Parser

    p = _Parser(prog="shockenv train --engine rllib", description=__doc__.split("\n\n")[0],
                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--engine", choices=("rllib",), default="rllib", help=argparse.SUPPRESS)
    p.add_argument("--algo", choices=ALGOS, required=True)
    p.add_argument("--config", type=Path, default=None, help="RLlib config YAML (default configs/train/rllib_<algo>.yaml)")
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                   help="change the config: iterations, seed, env_kwargs.<name>, training.<name>, "
                        "env_runners.<name>, model.<name>, run.<name>, tune.<name> (repeatable)")
    p.add_argument("--seed", type=int, default=None)
    p.add_argument("--iterations", type=int, default=None, help="Algorithm.train() calls")
    p.add_argument("--fidelity", choices=("full", "reduced"), default=None, help="the env's damper fidelity")
    p.add_argument("--address", default=None,
                   help="an existing Ray cluster to join (e.g. 'auto' or 'ray://head:10001'; default: a local instance)")
    p.add_argument("--tune", action="store_true", help="a Ray Tune sweep over the config's tune block")
    p.add_argument("--out", type=Path, default=Path("runs"), help="parent of the run directory (default runs/)")
    p.add_argument("--name", default=None, help="run directory name (default rllib_<algo>_<timestamp>_s<seed>)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--print-config", action="store_true", help="print the resolved config and exit")
    return p


def main(argv: Sequence[str] | None = None) -> int:
    """``shockenv train --engine rllib`` (errors as one line, exit 2: :func:`shockenv.cli.run_command`)."""
    from shockenv.cli import run_command

    return run_command("train", _main, argv)


def _main(argv: Sequence[str] | None = None) -> int:
    from shockenv import _output
    from shockenv.cli import UsageError

    args = build_parser().parse_args(argv)
    if args.iterations is not None and args.iterations < 1:
        raise UsageError(f"argument --iterations: must be >= 1, got {args.iterations}")
    config = load_rllib_config(args.config, algo=args.algo, overrides=args.overrides, seed=args.seed,
                               iterations=args.iterations, fidelity=args.fidelity)
    if args.name is not None and (Path(args.name).name != args.name or args.name in (".", "..")
                                  or args.name.startswith(".")):
        raise UsageError(f"argument --name: expected a plain directory name, got {args.name!r}")
    if args.print_config:
        print(yaml.safe_dump(config.to_mapping(), sort_keys=False), end="")
        return 0
    _output.check_parent_dir(args.out, "argument --out")
    progress = False if args.no_progress else None
    if args.tune:
        run_dir = run_tune(config, args.out, name=args.name, address=args.address, progress_bar=progress)
    else:
        run_dir = run(config, args.out, name=args.name, address=args.address, progress_bar=progress)
    record = json.loads((run_dir / RUN_FILE).read_text(encoding="utf-8"))
    print(f"run directory: {run_dir}")
    print(f"{record['iterations']} iterations, {record['env_steps'] or 0:.0f} env steps in {record['elapsed_s']:.0f} s "
          f"({record['env_steps_per_s']} env steps/s), ray {record['ray']}")
    print(f"evaluate: shockenv evaluate {run_dir} --split validation")
    return 0


if __name__ == "__main__":
    sys.exit(main())
