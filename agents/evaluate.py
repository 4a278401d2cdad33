"""Evaluate a trained SB3 run next to the baseline controllers, in the controller benchmark.

    python scripts/evaluate.py runs/sac_20250101-120000_s0                 # full suite, held-out split
    python scripts/evaluate.py runs/ppo_... --suite ci --split all --controllers passive_nominal,skyhook
    python scripts/evaluate.py runs/ppo_... --fidelity full --best --workers 2 --out results/ppo_full

The policy (:func:`agents.sb3_policy.load_run`) joins the baselines in
:func:`agents.benchmark.run_benchmark`: the same seeded scenarios, the same per-episode
metrics (``episode_metrics``), each relative to passive nominal on the same scenario, and the
same outputs (``results.json``, ``results.csv``, ``summary.md``, plots) in the output
directory (default ``<run>/evaluation_<suite>_<split>[_<fidelity>]``). The environment is the
one the policy was trained on (the run's ``config.yaml``), its fidelity optionally changed.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

#: the baselines the policy is compared with by default (passive nominal is the reference)
DEFAULT_BASELINES = ("passive_nominal", "skyhook", "groundhook")


def _suite(suite: Any, split: str, scenarios: Sequence[Any] | None):
    from agents.benchmark import BenchmarkScenario, Suite, load_suite

    if scenarios is not None:
        items = tuple(s if isinstance(s, BenchmarkScenario) else BenchmarkScenario(**dict(s)) for s in scenarios)
        return Suite(name="custom", scenarios=items, description="scenarios given to scripts/evaluate.py")
    return load_suite(suite).select(split)


def run(run_dir: str | Path, *, suite: Any = "full", split: str = "heldout",
        scenarios: Sequence[Any] | None = None, controllers: Sequence[str] | Mapping[str, Any] = DEFAULT_BASELINES,
        fidelity: str | None = None, checkpoint: str = "model.zip", workers: int = 1, out: str | Path | None = None,
        progress: bool = True, write: bool = True):
    """Benchmark the run's policy against ``controllers`` and write the results; returns the
    ``agents.benchmark.BenchmarkResult`` (the policy is the controller ``sb3_<algo>``).

    ``suite``: a suite name in ``configs/benchmark/``, a YAML path or a ``Suite``, restricted to
    ``split`` (``heldout``, ``tuning`` or ``all``); or ``scenarios``: a list of
    ``BenchmarkScenario`` or their mappings (then ``suite`` and ``split`` are ignored).
    ``checkpoint``: ``model.zip`` (final) or ``best/best_model.zip``. ``workers > 1`` runs in
    processes, each loading the policy from the run directory.
    """
    import torch

    from agents.benchmark import run_benchmark, write_results
    from agents.sb3_policy import load_run
    from shockenv.envs import make_config

    torch.set_num_threads(1)
    run_dir = Path(run_dir)
    policy = load_run(run_dir, checkpoint=checkpoint)
    chosen = _suite(suite, split, scenarios)
    env_cfg = make_config(policy.env_config, fidelity=fidelity)
    lineup: dict[str, Any] = (dict(controllers) if isinstance(controllers, Mapping)
                              else {name: None for name in controllers})
    if policy.name in lineup:
        raise ValueError(f"controller name {policy.name!r} is taken by the policy")
    lineup[policy.name] = policy
    result = run_benchmark(lineup, chosen, env_kwargs={"config": env_cfg}, workers=workers, progress=progress)
    if write:
        if out is None:
            tag = chosen.name if scenarios is not None else f"{chosen.name}_{split}"
            best = "_best" if checkpoint != "model.zip" else ""
            out = run_dir / f"evaluation_{tag}{'_' + fidelity if fidelity else ''}{best}"
        write_results(result, out)
        if progress:
            print(f"results written to {out}", file=sys.stderr)
    return result


def main(argv: Sequence[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="shockenv evaluate", description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("run_dir", type=Path, help="a training run directory (scripts/train.py)")
    p.add_argument("--suite", default="full", help="benchmark suite name (configs/benchmark/) or YAML path")
    p.add_argument("--split", default="heldout", choices=("heldout", "tuning", "all"))
    p.add_argument("--controllers", default=",".join(DEFAULT_BASELINES),
                   help="comma-separated baselines (default %(default)s; 'all' for every baseline)")
    p.add_argument("--fidelity", choices=("full", "reduced"), default=None,
                   help="evaluate on this damper fidelity (default: the one trained on)")
    p.add_argument("--best", action="store_true", help="the EvalCallback's best model instead of the final one")
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--out", type=Path, default=None)
    p.add_argument("--no-progress", action="store_true")
    args = p.parse_args(argv)
    if args.controllers == "all":
        from agents.controllers import DEFAULT_CONTROLLERS
        names: Sequence[str] = DEFAULT_CONTROLLERS
    else:
        names = [n.strip() for n in args.controllers.split(",") if n.strip()]
    result = run(args.run_dir, suite=args.suite, split=args.split, controllers=names, fidelity=args.fidelity,
                 checkpoint="best/best_model.zip" if args.best else "model.zip", workers=args.workers,
                 out=args.out, progress=not args.no_progress)
    print(result.summary_markdown())
    return 0


if __name__ == "__main__":
    sys.exit(main())
