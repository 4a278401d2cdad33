"""Train a Stable-Baselines3 agent (PPO or SAC) on MonoShock-v0.

    python scripts/train.py --algo sac                       # configs/train/sac_sensors.yaml
    python scripts/train.py --algo ppo --total-timesteps 200000 --seed 1 --n-envs 8
    python scripts/train.py --algo sac --set learning_rate=0.0001 --set env_kwargs.obs_mode=sensors
    python scripts/train.py --algo ppo --fidelity full --out runs/ --print-config   # show, do not train

The config (``--config``, default ``configs/train/<algo>_sensors.yaml``, the shipped policy's
recipe) is in RL Zoo's format, see
``agents/training.py``; ``--set dotted.key=value`` changes it (an unknown key is an error).
The run directory ``<out>/<algo>_<YYYYmmdd-HHMMSS>_s<seed>/`` receives:

* ``config.yaml``: the resolved TrainConfig (``train``) and EnvConfig (``env``);
* ``model.zip``, ``vecnormalize.pkl``: the final policy and its observation statistics (or the best
  one, with the final in ``final/``: ``training.keep_checkpoint``);
* ``best/``: the best policy by the EvalCallback (with its statistics), ``checkpoints/``;
* ``monitor.csv`` (training episodes), ``eval/evaluations.npz`` (EvalCallback), ``tb/`` (TensorBoard);
* ``eval.json``: the kept policy on the evaluation roads (training.eval_scenarios) next to passive nominal and skyhook
  (Wk r.m.s. body acceleration, r.m.s. dynamic tyre load, return, ratios to passive nominal);
* ``learning_curve.png``: episode return, and Wk r.m.s. and tyre load vs passive nominal on the
  evaluation roads, against timesteps (``eval/metrics.npz``, ``eval/baselines.npz``).

Training runs on ``MonoShockSB3VecEnv`` (all cars in one compiled step) wrapped in
``VecMonitor`` and ``VecNormalize``; evaluation during training uses a separate env whose cars
each drive one fixed evaluation road (:class:`FixedScenarioVecEnv`), with the training env's
normalisation statistics copied over before each evaluation (EvalCallback does this).
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import sys
import time
import warnings
from datetime import datetime
from pathlib import Path
from typing import Any, Sequence

import numpy as np
import yaml
from gymnasium.utils import seeding
from stable_baselines3.common.callbacks import BaseCallback, CheckpointCallback, EvalCallback
from stable_baselines3.common.vec_env import VecMonitor, VecNormalize

from shockenv.agents.sb3_policy import CONFIG_FILE, MODEL_FILE, VECNORMALIZE_FILE, load_run
from shockenv.agents.training import (ALGOS, EVAL_METRIC_KEYS, TrainConfig, algo_class, load_train_config,
                                      scenario_summary)
from shockenv.config import to_mapping
from shockenv.envs import MonoShockEnv
from shockenv.envs.sb3 import MonoShockSB3VecEnv
from shockenv.metrics import METRICS
from shockenv.scenario import Scenario


class FixedScenarioVecEnv(MonoShockSB3VecEnv):
    """One car per fixed scenario: car ``i`` always drives ``scenarios[i]`` (every reset, including
    SB3's automatic reset at the end of an episode), reseeded, so evaluations are repeatable."""

    def __init__(self, scenarios: Sequence[Scenario], **env_kwargs: Any) -> None:
        self.scenarios = tuple(scenarios)
        super().__init__(len(self.scenarios), **env_kwargs)

    def _reset_car(self, i: int) -> None:
        sc = self.scenarios[i]
        rng, _ = seeding.np_random(sc.seed)
        self.core.reset_car(i, rng, sc.options)
        self.reset_infos[i] = self.core.info(i)

    def reset(self):
        for i in range(self.num_envs):
            self._reset_car(i)
        self._reset_seeds()
        self._reset_options()
        return self.core.observations()

    def step_wait(self):
        obs, rewards, dones, infos = super().step_wait()  # finished cars were reset onto random roads:
        for i in np.flatnonzero(dones):  # put them back on their own
            self._reset_car(int(i))
            obs[i] = self.core.observation(int(i))
        return obs, rewards, dones, infos


class ForgetLogDir(BaseCallback):
    """Once ``learn`` has opened its TensorBoard writer, clear the model's ``tensorboard_log``, so
    that no saved model (final, best, checkpoints) carries that absolute path: it points into the
    run's ``.partial`` directory, gone once the run is renamed, and into this machine's disk in a
    shipped policy (a resumed ``learn`` would recreate it there)."""

    def _on_training_start(self) -> None:
        self.model.tensorboard_log = None

    def _on_step(self) -> bool:
        return True


class SaveVecNormalizeOnBest(BaseCallback):
    """Save the training env's VecNormalize statistics next to EvalCallback's best model."""

    def __init__(self, path: Path) -> None:
        super().__init__()
        self.path = path

    def _on_step(self) -> bool:
        vn = self.model.get_vec_normalize_env()
        if vn is not None:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            vn.save(str(self.path))
        return True


class MetricsEvalCallback(EvalCallback):
    """EvalCallback that also measures, at every evaluation, each evaluation road's Wk r.m.s. body
    acceleration and r.m.s. dynamic tyre load (the benchmark's metrics, from the env's per-step
    sums), and their mean ratios to ``reference`` (passive nominal on the same roads). They go to
    TensorBoard (``eval/wk_rms_ratio``, ``eval/tyre_rms_ratio``) and ``<log_path>/metrics.npz``.
    The evaluation env must run one episode per car (:class:`FixedScenarioVecEnv`)."""

    def __init__(self, eval_env, reference: dict[str, np.ndarray], **kwargs: Any) -> None:
        super().__init__(eval_env, **kwargs)
        self.reference = {k: np.asarray(v, dtype=float) for k, v in reference.items()}
        n = eval_env.num_envs
        self._sums, self._steps = np.zeros((n, 2)), np.zeros(n)
        self.history: dict[str, list] = {"timesteps": [], "wk_rms_mps2": [], "tyre_load_rms_rel": []}

    def _log_success_callback(self, locals_: dict[str, Any], globals_: dict[str, Any]) -> None:
        super()._log_success_callback(locals_, globals_)
        i, info = locals_["i"], locals_["info"]
        self._sums[i] += (info["wk_acc_sq_mean_m2ps4"], info["tyre_load_rel_sq_mean"])
        self._steps[i] += 1

    def _on_step(self) -> bool:
        due = self.eval_freq > 0 and self.n_calls % self.eval_freq == 0
        if due:
            self._sums[:], self._steps[:] = 0.0, 0
        go_on = super()._on_step()
        if due and self._steps.all():
            wk, tyre = np.sqrt(self._sums / self._steps[:, None]).T
            h = self.history
            h["timesteps"].append(self.num_timesteps)
            h["wk_rms_mps2"].append(wk)
            h["tyre_load_rms_rel"].append(tyre)
            self.logger.record("eval/wk_rms_ratio", float(np.mean(wk / self.reference["wk_rms_mps2"])))
            self.logger.record("eval/tyre_rms_ratio", float(np.mean(tyre / self.reference["tyre_load_rms_rel"])))
            if self.log_path is not None:
                np.savez(Path(self.log_path).parent / "metrics.npz", **{k: np.asarray(v) for k, v in h.items()},
                         **{f"reference_{k}": v for k, v in self.reference.items()})
        return go_on


def baseline_summaries(config: TrainConfig, env: Any) -> dict[str, dict[str, dict[str, float]]]:
    """``episode_summary`` of each available baseline of ``config.run.baselines`` on each
    evaluation road, driven in ``env``: baseline, then scenario name."""
    out = {}
    for name in config.run.baselines:
        try:
            ctrl = _baseline(name)
        except (KeyError, ValueError, ImportError) as exc:
            print(f"eval: baseline {name!r} not available ({exc}); skipped", file=sys.stderr)
            continue
        # each episode normalised by its own car's static tyre load (randomised or pinned cars)
        out[name] = {sc.name: scenario_summary(env, ctrl, sc) for sc in config.run.eval_scenarios}
    return out


def _per_road(summaries: dict[str, dict[str, float]], config: TrainConfig) -> dict[str, np.ndarray]:
    """Wk r.m.s. and tyre r.m.s. of one controller's summaries as arrays over the evaluation roads."""
    return {k: np.array([summaries[sc.name][k] for sc in config.run.eval_scenarios]) for k in EVAL_METRIC_KEYS}


def _set_threads(config: TrainConfig) -> None:
    import numba
    import torch

    numba.set_num_threads(max(1, min(config.run.numba_threads, numba.config.NUMBA_NUM_THREADS)))
    torch.set_num_threads(config.run.torch_threads)


def _run_dir(out: Path, config: TrainConfig, name: str | None) -> tuple[Path, Path]:
    """The run directory's final path and the hidden ``.<name>.partial`` directory the run is
    written in (renamed onto the final path when the run is complete)."""
    stem = name or f"{config.algo}_{datetime.now():%Y%m%d-%H%M%S}_s{config.seed}"
    out.mkdir(parents=True, exist_ok=True)
    path, k = out / stem, 1
    while True:
        partial = out / f".{path.name}.partial"
        if not path.exists():
            try:
                partial.mkdir()  # exclusive: two runs never share one
                return path, partial
            except FileExistsError:
                pass
        k += 1
        path = out / f"{stem}_{k}"


def write_config(run_dir: Path, config: TrainConfig) -> Path:
    """``config.yaml``: ``train`` (the TrainConfig) and ``env`` (the resolved EnvConfig)."""
    path = run_dir / CONFIG_FILE
    with path.open("w", encoding="utf-8") as fh:
        fh.write(f"# resolved training configuration, written by scripts/train.py on {datetime.now():%Y-%m-%d %H:%M}\n")
        yaml.safe_dump({"train": config.to_mapping(), "env": to_mapping(config.env_config())}, fh, sort_keys=False)
    return path


# --------------------------------------------------------------------------- final evaluation
def _baseline(name: str):
    """A baseline controller by name (tuned gains from configs/agents/ where they exist)."""
    from shockenv.agents.controllers import make_controller

    return make_controller(name)


def evaluate_final(run_dir: Path, config: TrainConfig, checkpoint: str = MODEL_FILE,
                   baselines: dict[str, dict[str, dict[str, float]]] | None = None) -> dict[str, Any]:
    """The saved policy and the baselines on the evaluation roads; returns what eval.json holds.
    ``baselines``: :func:`baseline_summaries` already driven in the run's env (else driven here)."""
    policy = load_run(run_dir, checkpoint=checkpoint)
    env = policy.make_env()
    per = dict(baselines) if baselines is not None else baseline_summaries(config, env)
    per[policy.name] = {sc.name: scenario_summary(env, policy, sc) for sc in config.run.eval_scenarios}
    ref = per["passive_nominal"]
    keys = (*EVAL_METRIC_KEYS, "return")
    out: dict[str, Any] = {}
    for cname, rows in per.items():
        ratios = {k: float(np.mean([rows[s][k] / ref[s][k] for s in rows])) for k in EVAL_METRIC_KEYS}
        out[cname] = {"per_scenario": rows, "mean": {k: float(np.mean([r[k] for r in rows.values()])) for k in keys},
                      "ratio_vs_passive_nominal": ratios}
    env.close()
    return {"policy": policy.name, "checkpoint": checkpoint,
            "scenarios": [s.to_mapping() for s in config.run.eval_scenarios],
            "env": {"fidelity": policy.env_config.fidelity, "episode_duration_s": policy.env_config.episode_duration_s,
                    "obs_mode": policy.env_config.observation.mode, "action_mode": policy.env_config.action.mode},
            "metrics": {**{m.key: f"{m.description} [{m.unit}]" for m in METRICS if m.key in EVAL_METRIC_KEYS},
                        "return": "episode return (env reward, unnormalised)",
                        "ratio_vs_passive_nominal": "mean over the scenarios of value / passive nominal's"},
            "controllers": out}


# --------------------------------------------------------------------------- learning curve
def _monitor_rows(path: Path) -> np.ndarray:
    """A VecMonitor CSV's rows (return, length, wall time [s]; no rows: shape (0, 3))."""
    if not path.is_file():
        return np.zeros((0, 3))
    rows = [line.split(",") for line in path.read_text(encoding="utf-8").splitlines()[2:] if line.strip()]
    return np.asarray(rows, dtype=float) if rows else np.zeros((0, 3))


def read_monitor(path: Path) -> tuple[np.ndarray, np.ndarray]:
    """(timesteps at episode end, episode return) from a VecMonitor CSV (cumulative episode lengths)."""
    data = _monitor_rows(path)
    return np.cumsum(data[:, 1]), data[:, 0]


def plot_learning_curve(run_dir: Path, path: Path, evaluation: dict[str, Any] | None = None,
                        name: str | None = None) -> Path:
    """Top: training episode returns (random roads) and EvalCallback returns (evaluation roads)
    against timesteps, with the wall-clock (the monitor's episode end times) on a top axis and
    the throughput in the title (``evaluation["training"]``). Bottom (when ``eval/metrics.npz``
    exists): the policy's Wk r.m.s. body acceleration and r.m.s. dynamic tyre load on the
    evaluation roads, as mean ratios to passive nominal, with the baselines' ratios as dashed
    lines. ``name``: the run's name in the title (default the directory's)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    metrics_path, baselines_path = run_dir / "eval" / "metrics.npz", run_dir / "eval" / "baselines.npz"
    with_metrics = metrics_path.is_file()
    fig = Figure(figsize=(9.0, 7.6 if with_metrics else 4.8), dpi=110, layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(2 if with_metrics else 1, 1, sharex=True, squeeze=False)[:, 0]
    ax = axes[0]
    rows = _monitor_rows(run_dir / "monitor.csv")
    t, r = np.cumsum(rows[:, 1]), rows[:, 0]
    if t.size:
        ax.plot(t, r, ".", color="0.7", ms=3, label="training episodes (random roads)")
        k = max(1, min(20, t.size // 5))
        if t.size >= k:
            ax.plot(t[k - 1:], np.convolve(r, np.ones(k) / k, mode="valid"), color="0.3", lw=1.2,
                    label=f"training, mean of {k}")
    npz = run_dir / "eval" / "evaluations.npz"
    if npz.is_file():
        with np.load(npz) as d:
            ts, res = d["timesteps"], d["results"]
        if ts.size:
            ax.errorbar(ts, res.mean(axis=1), yerr=res.std(axis=1), fmt="o-", color="C0", capsize=3,
                        label="EvalCallback, evaluation roads (mean, std)")
    if evaluation is not None:
        for i, (cname, row) in enumerate(evaluation["controllers"].items()):
            if cname == evaluation["policy"]:
                continue
            ax.axhline(row["mean"]["return"], color=f"C{i + 1}", ls="--", lw=1.0,
                       label=f"{cname}, evaluation roads")
        kept = evaluation.get("training", {}).get("kept_checkpoint", {})
        if kept.get("checkpoint") == "best":  # the run's model.zip is this evaluation's policy
            for a in axes:
                a.axvline(kept["timesteps"], color="C0", ls=":", lw=1.2)
            ax.plot([], [], color="C0", ls=":", label=f"kept policy (best, {kept['timesteps']:,} steps)")
    ax.set_ylabel("episode return")
    title = f"{name or run_dir.name}: learning curve"
    tr = (evaluation or {}).get("training", {})
    if tr.get("timesteps") and tr.get("elapsed_s"):
        title += (f"\n{tr['timesteps']:,} steps in {tr['elapsed_s'] / 60:.1f} min wall-clock"
                  + (f", {tr['timesteps_per_s']:,.0f} steps/s learning" if tr.get("timesteps_per_s") else ""))
    ax.set_title(title)
    if t.size >= 2:  # timesteps -> wall-clock minutes since the monitor's start (its episode end times)
        steps, minutes = t, rows[:, 2] / 60.0
        top = ax.secondary_xaxis("top", functions=(lambda x: np.interp(x, steps, minutes),
                                                    lambda m: np.interp(m, minutes, steps)))
        top.set_xlabel("wall-clock [min]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize="small")
    if with_metrics:
        ax = axes[1]
        with np.load(metrics_path) as m:
            ts = m["timesteps"]
            ref = {k: m[f"reference_{k}"] for k in ("wk_rms_mps2", "tyre_load_rms_rel")}
            series = {k: (m[k] / ref[k]).mean(axis=1) for k in ref}
        styles = {"wk_rms_mps2": ("C0", "Wk r.m.s. body acceleration"), "tyre_load_rms_rel": ("C3", "r.m.s. dynamic tyre load")}
        for k, (colour, label) in styles.items():
            ax.plot(ts, series[k], "o-", color=colour, ms=3, label=f"policy: {label}")
        if baselines_path.is_file():
            with np.load(baselines_path) as b:
                names = sorted({key.split("__")[0] for key in b.files} - {"passive_nominal"})
                for j, name in enumerate(names):
                    for k, (colour, _) in styles.items():
                        ax.axhline(float(np.mean(b[f"{name}__{k}"] / ref[k])), color=colour, ls=("--", ":", "-.")[j % 3],
                                   lw=1.0, label=f"{name}: {'a_w' if k == 'wk_rms_mps2' else 'tyre'}")
        ax.axhline(1.0, color="0.5", lw=0.8)
        ax.set_ylabel("ratio to passive nominal")
        ax.grid(alpha=0.3)
        ax.legend(fontsize="small", ncol=2)
    axes[-1].set_xlabel("timesteps")
    fig.savefig(path, format="png")
    return path


# --------------------------------------------------------------------------- training
def _keep_checkpoint(run_dir: Path, keep: str, normalized: bool) -> dict[str, Any]:
    """Make ``model.zip`` (and its statistics) the policy ``keep`` names (RunSettings.keep_checkpoint):
    for ``best``, the evaluation callback's best goes there and the last step's moves to ``final/``."""
    if keep == "final":
        return {"checkpoint": "final"}
    if not (run_dir / "best" / "best_model.zip").is_file():  # stopped before its first evaluation
        print("keep_checkpoint = 'best': no evaluation before the run ended; model.zip is the final policy",
              file=sys.stderr)
        return {"checkpoint": "final", "requested": "best", "reason": "no evaluation before the run ended"}
    with np.load(run_dir / "eval" / "evaluations.npz") as e:  # EvalCallback saves on a strictly higher mean
        means = e["results"].mean(axis=1)
        best_step = int(e["timesteps"][int(np.argmax(means))])
    files = [MODEL_FILE] + ([VECNORMALIZE_FILE] if normalized else [])
    (run_dir / "final").mkdir()
    for f in files:
        os.replace(run_dir / f, run_dir / "final" / f)
        shutil.copy2(run_dir / "best" / ("best_model.zip" if f == MODEL_FILE else f), run_dir / f)
    return {"checkpoint": "best", "timesteps": best_step, "eval_mean_return": float(means.max())}


def run(config: TrainConfig, out: str | Path = "runs", *, name: str | None = None,
        progress_bar: bool | None = None, extra_callbacks: Sequence[BaseCallback] = ()) -> Path:
    """Train ``config`` into a new run directory under ``out``; return the run directory."""
    _set_threads(config)
    final_dir, run_dir = _run_dir(Path(out), config, name)  # written in run_dir, renamed at the end
    write_config(run_dir, config)
    env_cfg = config.env_config()
    rs = config.run
    n_envs = config.n_envs

    venv = MonoShockSB3VecEnv(n_envs, config=env_cfg)
    eval_env = FixedScenarioVecEnv(rs.eval_scenarios, config=env_cfg)
    if rs.residual_controller:  # the agent's actions correct a classic law's (agents.residual)
        from .residual import residual_vec_env

        venv = residual_vec_env(venv, rs.residual_controller, rs.residual_scale)
        eval_env = residual_vec_env(eval_env, rs.residual_controller, rs.residual_scale)
    venv = VecMonitor(venv, filename=str(run_dir / "monitor.csv"))
    eval_env = VecMonitor(eval_env)
    if config.normalize.enabled:
        venv = VecNormalize(venv, **config.vecnormalize_kwargs())
        eval_env = VecNormalize(eval_env, training=False, **{**config.vecnormalize_kwargs(), "norm_reward": False})

    cls = algo_class(config.algo)
    model = cls(config.policy, venv, seed=config.seed, tensorboard_log=str(run_dir / "tb"), verbose=rs.verbose,
                device=rs.device, **config.model_kwargs())

    warm = None
    if rs.warm_start_controller:
        from .warm_start import collect_demonstrations, warm_start_ppo, warm_start_sac

        started = time.perf_counter()
        demos = collect_demonstrations(rs.warm_start_controller, env_cfg, rs.warm_start_episodes,
                                       seed=10_000 + config.seed,  # roads apart from the training env's
                                       action_noise_std=rs.warm_start_action_noise)
        if config.algo == "sac":
            warm = warm_start_sac(model, venv, demos, epochs=rs.warm_start_epochs, td_steps=rs.warm_start_td_steps,
                                  seed=config.seed)
        else:
            warm = warm_start_ppo(model, venv, demos, epochs=rs.warm_start_epochs, seed=config.seed)
        warm = {"controller": rs.warm_start_controller, **warm, "elapsed_s": round(time.perf_counter() - started, 2)}
        print(f"warm start from {rs.warm_start_controller}: {warm}", file=sys.stderr)

    callbacks: list[BaseCallback] = [ForgetLogDir()]
    baselines = None
    if rs.eval_freq > 0:
        ref_env = MonoShockEnv(config=env_cfg)
        baselines = baseline_summaries(config, ref_env)  # reused by the final evaluation
        ref_env.close()
        (run_dir / "eval").mkdir(exist_ok=True)
        np.savez(run_dir / "eval" / "baselines.npz",
                 **{f"{b}__{k}": v for b, rows in baselines.items() for k, v in _per_road(rows, config).items()})
        callbacks.append(MetricsEvalCallback(
            eval_env, _per_road(baselines["passive_nominal"], config), n_eval_episodes=len(rs.eval_scenarios),
            eval_freq=max(rs.eval_freq // n_envs, 1),
            log_path=str(run_dir / "eval"), best_model_save_path=str(run_dir / "best"), deterministic=True,
            callback_on_new_best=(SaveVecNormalizeOnBest(run_dir / "best" / VECNORMALIZE_FILE)
                                  if config.normalize.enabled else None), verbose=rs.verbose))
    if rs.checkpoint_freq > 0:
        callbacks.append(CheckpointCallback(max(rs.checkpoint_freq // n_envs, 1), str(run_dir / "checkpoints"),
                                            name_prefix=config.algo, save_vecnormalize=config.normalize.enabled))
    if rs.warm_start_bc_weight:
        from .warm_start import demonstration_regulariser

        callbacks.append(demonstration_regulariser(demos, rs.warm_start_bc_weight, seed=config.seed))
    callbacks.extend(extra_callbacks)

    started = time.perf_counter()
    interrupted = False
    try:
        with warnings.catch_warnings():
            warnings.filterwarnings("ignore", message="rich is experimental")  # tqdm.rich, SB3's progress bar
            model.learn(config.total_timesteps, callback=callbacks, tb_log_name=config.algo,
                        progress_bar=rs.progress_bar if progress_bar is None else progress_bar)
    except KeyboardInterrupt:
        interrupted = True
        print(f"\ninterrupted at {model.num_timesteps} timesteps; saving", file=sys.stderr)
    learning = time.perf_counter() - started
    elapsed = learning + (warm["elapsed_s"] if warm else 0.0)  # the run's wall-clock, warm start included
    model.save(run_dir / MODEL_FILE)
    if config.normalize.enabled:
        venv.save(str(run_dir / VECNORMALIZE_FILE))
    venv.close()
    eval_env.close()
    kept = _keep_checkpoint(run_dir, rs.keep_checkpoint, config.normalize.enabled)

    evaluation = evaluate_final(run_dir, config, baselines=baselines)
    _, train_returns = read_monitor(run_dir / "monitor.csv")
    evaluation["training"] = {
        "timesteps": int(model.num_timesteps), "elapsed_s": round(elapsed, 2),
        "timesteps_per_s": round(model.num_timesteps / learning, 1) if learning > 0 else None,  # PPO/SAC alone
        "episodes": int(train_returns.size), "interrupted": interrupted,
        "last_episodes_mean_return": float(train_returns[-20:].mean()) if train_returns.size else None,
    }
    evaluation["training"]["kept_checkpoint"] = kept
    if warm is not None:
        evaluation["training"]["warm_start"] = warm
    (run_dir / "eval.json").write_text(json.dumps(evaluation, indent=1) + "\n", encoding="utf-8")
    plot_learning_curve(run_dir, run_dir / "learning_curve.png", evaluation, name=final_dir.name)
    os.replace(run_dir, final_dir)  # a run directory is complete or absent
    return final_dir


def summary(evaluation: dict[str, Any]) -> str:
    """A few lines: each controller's means over the evaluation roads and ratios to passive nominal."""
    lines = [f"{'controller':<18} {'a_w rms [m/s2]':>15} {'tyre rms [-]':>13} {'return':>10}   vs passive nominal"]
    for cname, row in evaluation["controllers"].items():
        m, q = row["mean"], row["ratio_vs_passive_nominal"]
        lines.append(f"{cname:<18} {m['wk_rms_mps2']:>15.4f} {m['tyre_load_rms_rel']:>13.4f} {m['return']:>10.1f}   "
                     f"a_w x{q['wk_rms_mps2']:.3f}, tyre x{q['tyre_load_rms_rel']:.3f}")
    return "\n".join(lines)


def build_parser() -> argparse.ArgumentParser:
    from shockenv.cli import _Parser

    p = _Parser(prog="shockenv train", description=__doc__.split("\n\n")[0],
                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--engine", choices=("sb3", "rllib"), default="sb3",
                   help="sb3 (default): Stable-Baselines3, this parser; rllib: Ray RLlib, see "
                        "`shockenv train --engine rllib --help` (agents/rllib/train.py)")
    p.add_argument("--algo", choices=ALGOS, required=True)
    p.add_argument("--config", type=Path, default=None, help="RL Zoo-format YAML (default configs/train/<algo>_sensors.yaml, the shipped policy's recipe)")
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                   help="change the config: total_timesteps, n_envs, seed, hyperparams.<name> or a bare "
                        "hyperparameter name, env_kwargs.<name>, normalize.<name>, run.<name> (repeatable)")
    p.add_argument("--seed", type=int, default=None)
    p.add_argument("--n-envs", type=int, default=None)
    p.add_argument("--total-timesteps", type=int, default=None)
    p.add_argument("--fidelity", choices=("full", "reduced"), default=None, help="the env's damper fidelity")
    p.add_argument("--out", type=Path, default=Path("runs"), help="parent of the run directory (default runs/)")
    p.add_argument("--name", default=None, help="run directory name (default <algo>_<timestamp>_s<seed>)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--print-config", action="store_true", help="print the resolved config (RL Zoo format) and exit")
    return p


def main(argv: Sequence[str] | None = None) -> int:
    """``shockenv train`` (errors as one line, exit 2: :func:`shockenv.cli.run_command`)."""
    from shockenv.cli import run_command

    return run_command("train", _main, argv)


def _main(argv: Sequence[str] | None = None) -> int:
    """``shockenv train``: usage, config and output errors raise ``UsageError`` / ``ConfigError`` /
    ``OutputError`` (``shockenv.cli.main`` prints them as one line, exit 2) before training starts."""
    from shockenv import _output
    from shockenv.cli import UsageError

    from shockenv.cli import _train_engine

    if _train_engine(list(sys.argv[1:] if argv is None else argv)) == "rllib":  # scripts/train.py --engine rllib
        from shockenv.agents.rllib.train import _main as rllib_main

        return rllib_main(argv)
    args = build_parser().parse_args(argv)
    config = load_train_config(args.config, algo=args.algo, overrides=args.overrides, seed=args.seed,
                               n_envs=args.n_envs, total_timesteps=args.total_timesteps, fidelity=args.fidelity)
    if args.name is not None and (Path(args.name).name != args.name or args.name in (".", "..")
                                  or args.name.startswith(".")):
        raise UsageError(f"argument --name: expected a plain directory name, got {args.name!r}")
    if args.print_config:
        print(yaml.safe_dump({**config.to_zoo(), "training": config.to_mapping()["run"]}, sort_keys=False), end="")
        return 0
    _output.check_parent_dir(args.out, "argument --out")
    for name in config.run.baselines:  # a missing gains file: ConfigError now, not after training
        _baseline(name)
    run_dir = run(config, args.out, name=args.name, progress_bar=False if args.no_progress else None)
    evaluation = json.loads((run_dir / "eval.json").read_text(encoding="utf-8"))
    tr = evaluation["training"]
    print(f"run directory: {run_dir}")
    print(f"{tr['timesteps']} timesteps in {tr['elapsed_s']:.0f} s ({tr['timesteps_per_s']:.0f}/s), "
          f"{tr['episodes']} training episodes, last mean return {tr['last_episodes_mean_return']}")
    print(summary(evaluation))
    return 0


if __name__ == "__main__":
    sys.exit(main())
