"""Evaluate a trained SB3 run next to the baseline controllers, in the controller benchmark.

    python scripts/evaluate.py runs/sac_20250101-120000_s0                 # full suite, held-out split
    python scripts/evaluate.py runs/ppo_... --suite ci --split all --controllers passive_nominal,skyhook
    python scripts/evaluate.py runs/ppo_... --fidelity full --best --workers 2 --out results/ppo_full
    python scripts/evaluate.py runs/ppo_a_s0 runs/ppo_a_s1 runs/ppo_a_s2 --fidelity full   # seeds: mean +- std

The policy (:func:`shockenv.agents.sb3_policy.load_run`) joins the baselines in
:func:`shockenv.agents.benchmark.run_benchmark`: the same seeded scenarios, the same per-episode
metrics (``episode_metrics``), each relative to passive nominal on the same scenario, and the
same outputs (``results.json``, ``results.csv``, ``summary.md``, plots) in the output
directory (default ``<run>/evaluation_<suite>_<split>[_<fidelity>]``). The environment is the
one the policy was trained on (the run's ``config.yaml``), its fidelity optionally changed,
without its domain randomisation and on the default road settings: every controller meets the
suite's cars (the configured one, or a scenario's pinned car as in suite ``heldout_cars``) and the
suite's roads as ``shockenv benchmark`` drives them (the training's ``road.events_per_km`` would
scatter events over them).
"""

from __future__ import annotations

import argparse
import contextlib
import json
import sys
from collections.abc import Mapping, Sequence
from dataclasses import replace
from pathlib import Path
from typing import Any

#: the baselines the policy is compared with by default (passive nominal is the reference)
DEFAULT_BASELINES = ("passive_nominal", "skyhook", "groundhook")


def _is_shipped(run_dir: Path) -> bool:
    """Is ``run_dir`` one of the policies shipped inside the package?"""
    from shockenv.resources import policy_dir
    try:
        return run_dir.resolve() == policy_dir(run_dir.name).resolve()
    except FileNotFoundError:
        return False


def _suite(suite: Any, split: str, scenarios: Sequence[Any] | None):
    from shockenv.agents.benchmark import Suite, load_suite
    from shockenv.scenario import Scenario

    if scenarios is not None:
        items = tuple(s if isinstance(s, Scenario) else Scenario(**dict(s)) for s in scenarios)
        return Suite(name="custom", scenarios=items, description="scenarios given to scripts/evaluate.py")
    return load_suite(suite).select(split)


def _policy_names(policies: Sequence[Any]) -> list[str]:
    """``sb3_<algo>`` (``rllib_<algo>``) for one run; ``..._s<seed>`` for several (numbered if seeds repeat)."""
    if len(policies) == 1:
        return [policies[0].name]
    names = [f"{p.name}_s{p.train_config.seed}" for p in policies]
    if len(set(names)) < len(names):
        names = [f"{p.name}_run{i}" for i, p in enumerate(policies)]
    return names


def load_policy(run_dir: Path, checkpoint: str = "model.zip"):
    """The policy of a run directory as a controller: an RLlib run (``rllib_run.json``, see
    ``shockenv.agents.rllib``) as an ``RLlibController``, any other as an ``SB3Controller``."""
    from shockenv.agents.rllib.policy import is_rllib_run, load_rllib_run
    from shockenv.agents.sb3_policy import load_run
    from shockenv.config import ConfigError

    if is_rllib_run(run_dir):
        if checkpoint != "model.zip":
            raise ConfigError(f"{run_dir}: an RLlib run keeps its final checkpoint only (no --best)")
        return load_rllib_run(run_dir)
    return load_run(run_dir, checkpoint=checkpoint)


def run(run_dir: str | Path | Sequence[str | Path], *, suite: Any = "full", split: str = "validation",
        scenarios: Sequence[Any] | None = None, controllers: Sequence[str] | Mapping[str, Any] = DEFAULT_BASELINES,
        fidelity: str | None = None, checkpoint: str = "model.zip", workers: int = 1, out: str | Path | None = None,
        progress: bool = True, write: bool = True, front: bool = True, law_fronts: Sequence[str] = ()):
    """Benchmark the run's policy against ``controllers`` and write the results; returns the
    ``shockenv.agents.benchmark.BenchmarkResult`` (the policy is the controller ``sb3_<algo>``,
    or ``rllib_<algo>`` for a run of ``shockenv train --engine rllib``: :func:`load_policy`).

    ``run_dir``: one run directory, or several (training seeds of one config): their policies
    are then named ``sb3_<algo>_s<seed>``, and ``seeds.md`` (``seeds.json``: its front-relative
    part, :func:`seed_front_gains`) in the output directory gives the
    mean and standard deviation over the runs (:func:`seed_summary_markdown`).
    ``suite``: a suite name in ``configs/benchmark/``, a YAML path or a ``Suite``, restricted to
    ``split`` (``validation`` for choices, ``test`` for the final report only, ``tuning`` or ``all``); or ``scenarios``: a list of
    ``shockenv.scenario.Scenario`` or their mappings (then ``suite`` and ``split`` are ignored).
    ``checkpoint``: ``model.zip`` (final) or ``best/best_model.zip``. ``workers > 1`` runs in
    processes, each loading the policy from the run directory. The environment is the first
    run's; the runs must share it. ``front``: measure against the passive Pareto front too (its
    settings' metrics are cached per physics configuration, see ``shockenv.agents.benchmark.front``).
    ``law_fronts``: laws whose own front every controller is measured against too
    (``shockenv.agents.benchmark.law_front``), as the runs' family in ``seeds.json``.
    """
    import torch

    from shockenv import _output
    from shockenv.agents.benchmark import run_benchmark, write_results
    from shockenv.config import ConfigError
    from shockenv.agents.sb3_policy import resolve_run_dir
    from shockenv.envs import make_config
    from shockenv.envs.config import RandomisationConfig, RoadConfig

    torch.set_num_threads(1)
    run_dirs = [resolve_run_dir(d) for d in ([run_dir] if isinstance(run_dir, (str, Path)) else run_dir)]
    if not run_dirs:
        raise ValueError("run_dir: give at least one training run directory")
    policies = [load_policy(d, checkpoint=checkpoint) for d in run_dirs]
    for d, p in zip(run_dirs[1:], policies[1:]):
        if p.env_config != policies[0].env_config:
            raise ConfigError(f"{d}: its environment differs from {run_dirs[0]}'s; evaluate them separately")
    names = _policy_names(policies)
    for p, name in zip(policies, names):
        p.name = name
    chosen = _suite(suite, split, scenarios)
    env_cfg = make_config(policies[0].env_config, fidelity=fidelity)
    # the benchmark reads its metrics from the physics, not the reward: skip the passive
    # reference run that reward.normalise_by = "passive" or relative_to_passive make at every reset
    # It runs on the suite's cars: the configured car, or a scenario's pinned one (suite
    # heldout_cars), never one drawn at reset by the training's domain randomisation (the front
    # and the baselines would each meet other cars). And on the suite's roads: its scenarios fix
    # class, speed and seed, but the training's road settings would still change them (events
    # scattered over each ISO road at events_per_km).
    env_cfg = replace(env_cfg, reward=replace(env_cfg.reward, normalise_by="none", relative_to_passive=False),
                      randomisation=RandomisationConfig(), road=RoadConfig())
    lineup: dict[str, Any] = (dict(controllers) if isinstance(controllers, Mapping)
                              else {name: None for name in controllers})
    for p in policies:
        if p.name in lineup:
            raise ConfigError(f"controller name {p.name!r} is taken by the policy")
        lineup[p.name] = p
    guard = contextlib.nullcontext()
    if write:
        if out is None:
            tag = chosen.name if scenarios is not None else f"{chosen.name}_{split}"
            best = "_best" if checkpoint != "model.zip" else ""
            suffix = f"{tag}{'_' + fidelity if fidelity else ''}{best}"
            if _is_shipped(run_dirs[0]):  # the package's own files stay as they are: write here
                out = Path.cwd() / f"evaluation_{run_dirs[0].name}_{suffix}"
            elif len(run_dirs) == 1:
                out = run_dirs[0] / f"evaluation_{suffix}"
            else:
                out = run_dirs[0].parent / f"evaluation_{suffix}_{len(run_dirs)}runs"
        out = _output.check_dir_target(out, "--out")  # before the run: writable, not in use, replaceable
        guard = _output.lock(out, "--out")
    with guard:
        result = run_benchmark(lineup, chosen, env_kwargs={"config": env_cfg}, workers=workers, progress=progress,
                               front=front, law_fronts=law_fronts)
        if write:
            extra = {}
            if len(policies) > 1:
                fg = seed_front_gains(result, names, _seed_split(result))
                extra["seeds.md"] = seed_summary_markdown(result, names, run_dirs, front_gains=fg)
                if fg is not None:
                    extra["seeds.json"] = json.dumps(fg, indent=1) + "\n"
            write_results(result, out, extra_files=extra)  # replaces the directory whole
            if progress:
                print(f"results written to {out}", file=sys.stderr)
    return result


#: the metrics of the acceptance table over training seeds (key, label)
SEED_METRICS = (("wk_rms_mps2", "a_w r.m.s."), ("tyre_load_rms_rel", "tyre load r.m.s."),
                ("vdv_mps175", "VDV"), ("travel_peak_m", "travel peak"))


def seed_statistics(result: Any, names: Sequence[str], split: str = "validation") -> dict[str, dict[str, float]]:
    """Per metric of :data:`SEED_METRICS`: mean and sample standard deviation over the policies
    ``names`` of the split's mean per-scenario change vs passive nominal (%)."""
    import numpy as np

    agg = result.aggregates[split if split in result.aggregates else "all"]
    stats = {}
    for key, _ in SEED_METRICS:
        values = np.array([agg[n]["mean_relative_pct"][key] for n in names])
        stats[key] = {"mean": float(values.mean()), "std": float(values.std(ddof=1)) if values.size > 1 else 0.0,
                      "values": values.tolist()}
    return stats


def seed_front_gains(result: Any, names: Sequence[str], split: str) -> dict[str, Any] | None:
    """The runs ``names`` as one policy family on the passive front of ``split``
    (:func:`agents.benchmark.front.family_gain`): the mean of the runs' a_w gains at equal tyre
    load, each run's own gain, and the family minus each other controller, with intervals from
    the benchmark's paired bootstrap (its recorded seed and resample count, the front recomputed
    on every resample). None without a front."""
    from shockenv.agents.benchmark.front import Plane, family_gain
    from shockenv.agents.benchmark.lineup import REFERENCE
    from shockenv.agents.benchmark.result import law_front_plane

    if not result.front_gains.get(split):
        return None
    ref = result.metrics[REFERENCE]
    plane = Plane.build({**result.front_metrics, REFERENCE: ref}, ref, result.front[split]["scenarios"])
    ctrl = {c: plane.normalise(result.metrics[c], ref) for c in result.controllers if c != REFERENCE}
    fam = family_gain(plane, ctrl, names, **result.bootstrap)
    out = {"split": split, "runs": list(names), "aw_gain_pts": fam["aw_gain_pts"], "tyre_pct": fam["tyre_pct"],
           "per_run_aw_gain_pts": {n: result.front_gains[split][n]["aw_gain_pts"]["mean"] for n in names},
           "minus": fam["aw_gain_minus"]}
    law_fronts = {}
    for law, lf in result.law_fronts.get(split, {}).items():
        law_plane = law_front_plane(result, law, lf["scenarios"])
        law_ctrl = {c: law_plane.normalise(result.metrics[c], ref) for c in names}
        law_fam = family_gain(law_plane, law_ctrl, names, **result.bootstrap)
        law_fronts[law] = {"aw_gain_pts": law_fam["aw_gain_pts"],
                           "per_run_aw_gain_pts": {n: lf["gains"][n]["aw_gain_pts"]["mean"] for n in names}}
    if law_fronts:
        out["law_fronts"] = law_fronts
    return out


def _seed_front_lines(fg: dict[str, Any], label: str) -> list[str]:
    from shockenv.agents.benchmark.report import _ci

    others = list(fg["minus"])
    runs = ", ".join(f"{n} {v:+.1f}" for n, v in fg["per_run_aw_gain_pts"].items())
    return ["", f"## a_w gain at equal tyre load vs the passive front, split {fg['split']} [pts]", "",
            "The mean of the runs' a_w gains, each at its own tyre load, and the family minus each controller; "
            "95 % intervals from the benchmark's paired bootstrap over the roads (the same resamples as every "
            "controller's gain, the front recomputed on each, the runs' mean taken on each).", "",
            "| policy | a_w gain | " + " | ".join(f"- {o}" for o in others) + " |",
            "|---|---:|" + "---:|" * len(others),
            f"| **{label}** | **{_ci(fg['aw_gain_pts'])}** | " + " | ".join(_ci(fg["minus"][o]) for o in others)
            + " |", "", f"Each run alone: {runs}.", *_law_front_lines(fg, label)]


def _law_front_lines(fg: dict[str, Any], label: str) -> list[str]:
    from shockenv.agents.benchmark.report import _ci

    lines = []
    for law, lf in fg.get("law_fronts", {}).items():
        runs = ", ".join(f"{n} {v:+.1f}" for n, v in lf["per_run_aw_gain_pts"].items())
        lines += ["", f"## a_w gain at equal tyre load vs the front of `{law}`, split {fg['split']} [pts]", "",
                  f"The same family statistic against the law's own front (the law at a grid of its gains; the "
                  f"benchmark's summary.md lists its settings): {label} **{_ci(lf['aw_gain_pts'])}**. "
                  f"Each run alone: {runs}."]
    return lines


def _seed_split(result: Any) -> str:
    """The split the seed summary reports: test if run, else validation, else tuning, else all."""
    return next((s for s in ("test", "validation", "tuning") if s in result.aggregates), "all")


def seed_summary_markdown(result: Any, names: Sequence[str], run_dirs: Sequence[Path] = (), *,
                          front_gains: dict[str, Any] | None = None) -> str:
    """A table of the policies' mean +- std over training seeds next to each baseline, and their
    front-relative gain as one family (``front_gains``: :func:`seed_front_gains` of the same
    split, computed here if not given)."""
    split = _seed_split(result)
    agg = result.aggregates[split]
    stats = seed_statistics(result, names, split)
    header = "| controller | " + " | ".join(f"{label} vs passive nominal [%]" for _, label in SEED_METRICS) + " |"
    lines = [f"# {len(names)} training runs on suite `{result.suite.name}`, split {split}", "",
             "Each cell: mean over the split's scenarios of the per-scenario change relative to passive nominal; "
             "for the policies, mean +- sample standard deviation over the runs.", "", header,
             "|---|" + "---:|" * len(SEED_METRICS)]
    for c in result.controllers:
        if c in names:
            continue
        lines.append(f"| {c} | " + " | ".join(f"{agg[c]['mean_relative_pct'][k]:+.1f}" for k, _ in SEED_METRICS)
                     + " |")
    algo = names[0].rsplit("_", 1)[0]
    lines.append(f"| **{algo}, {len(names)} runs** | "
                 + " | ".join(f"**{stats[k]['mean']:+.1f} +- {stats[k]['std']:.1f}**" for k, _ in SEED_METRICS) + " |")
    for n in names:
        lines.append(f"| {n} | " + " | ".join(f"{agg[n]['mean_relative_pct'][k]:+.1f}" for k, _ in SEED_METRICS)
                     + " |")
    fg = front_gains if front_gains is not None else seed_front_gains(result, names, split)
    if fg is not None:
        lines += _seed_front_lines(fg, f"{algo}, {len(names)} runs")
    if run_dirs:
        lines += ["", "Runs: " + ", ".join(f"`{d}`" for d in run_dirs)]
    return "\n".join(lines) + "\n"


def main(argv: Sequence[str] | None = None) -> int:
    """``shockenv evaluate`` (errors as one line, exit 2: :func:`shockenv.cli.run_command`)."""
    from shockenv.cli import run_command

    return run_command("evaluate", _main, argv)


def _main(argv: Sequence[str] | None = None) -> int:
    """``shockenv evaluate``: usage and file errors raise ``UsageError`` / ``ConfigError``
    (``shockenv.cli.main`` prints them as one line, exit 2) before any episode runs."""
    from shockenv.cli import UsageError, _add_law_front, _output_dir, _Parser, _positive_int

    p = _Parser(prog="shockenv evaluate", description=__doc__.split("\n\n")[0],
                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("run_dir", nargs="+",
                   help="a training run directory (scripts/train.py) or a shipped policy's name (ppo), or several "
                        "(seeds): mean +- std in seeds.md")
    p.add_argument("--suite", default="full", help="benchmark suite name (configs/benchmark/) or YAML path")
    p.add_argument("--split", default="validation", choices=("validation", "test", "tuning", "all"),
                   help="scenarios (default validation, for choices; test only for the final report)")
    p.add_argument("--controllers", default=",".join(DEFAULT_BASELINES),
                   help="comma-separated baselines (default %(default)s; 'all' for every baseline)")
    p.add_argument("--fidelity", choices=("full", "reduced"), default=None,
                   help="evaluate on this damper fidelity (default: the one trained on)")
    p.add_argument("--best", action="store_true", help="the EvalCallback's best model instead of the final one")
    p.add_argument("--workers", type=_positive_int, default=2)
    p.add_argument("--out", type=_output_dir, default=None,
                   help="output directory, replaced whole by this evaluation (default beside the run)")
    p.add_argument("--no-progress", action="store_true")
    _add_law_front(p)
    args = p.parse_args(argv)
    if args.controllers == "all":
        from shockenv.agents.controllers import DEFAULT_CONTROLLERS
        names: Sequence[str] = DEFAULT_CONTROLLERS
    else:
        names = [n.strip() for n in args.controllers.split(",") if n.strip()]
        from shockenv.agents.controllers import available_controllers
        unknown = [n for n in names if n not in available_controllers()]
        if unknown or not names:
            raise UsageError(f"argument --controllers: unknown controller(s) {', '.join(map(repr, unknown)) or '(none)'}; "
                             f"known: {', '.join(available_controllers())}")
    from shockenv.agents.benchmark import load_suite
    from shockenv.agents.sb3_policy import resolve_run_dir

    for d in args.run_dir:
        try:
            resolve_run_dir(d)
        except FileNotFoundError as exc:
            raise UsageError(f"argument run_dir: {exc}") from None
    suite = load_suite(args.suite)  # a bad suite: ConfigError naming the file, before the run
    try:
        suite.select(args.split)
    except ValueError as exc:
        raise UsageError(f"argument --split: {exc}") from None
    result = run(args.run_dir, suite=args.suite, split=args.split, controllers=names, fidelity=args.fidelity,
                 checkpoint="best/best_model.zip" if args.best else "model.zip", workers=args.workers,
                 out=args.out, progress=not args.no_progress, law_fronts=args.law_front)
    print(result.summary_markdown())
    if len(args.run_dir) > 1:
        names = [c for c in result.controllers if c.startswith(("sb3_", "rllib_"))]
        print(seed_summary_markdown(result, names, args.run_dir))
    return 0


if __name__ == "__main__":
    sys.exit(main())
