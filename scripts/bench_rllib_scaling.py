"""Env steps/s of RLlib PPO sampling against the number of env runners, on this machine.

    python scripts/bench_rllib_scaling.py                              # runners 0 1 2, 8 cars each
    python scripts/bench_rllib_scaling.py --runners 0 1 2 4 --envs-per-runner 16 --batch 8192 --rounds 5

Needs the rllib extra (its own venv: ray[rllib] pins gymnasium 1.2.2). For each runner count
the PPO algorithm of configs/train/rllib_ppo.yaml (its env: reduced fidelity, sensor
observation; ``--fidelity`` changes it) is built on a local Ray instance; one sample call warms
it up (numba's compiled step is loaded or compiled, connectors built), then ``--rounds`` calls
of RLlib's own ``synchronous_parallel_sample`` (what ``PPO.training_step`` does) collect
``--batch`` env steps each, split over the runners (0: the driver samples alone, with its
``--envs-per-runner`` cars). Columns: sampling env steps/s (median over the rounds, and its
min-max), the ratio to 0 runners, and with ``--train-iterations`` > 0, env steps/s of whole
``Algorithm.train()`` iterations (sampling plus PPO's 10 epochs of SGD on the batch, in the
driver). Wall-clock figures on a shared machine: run it with nothing else running.
"""

from __future__ import annotations

import shockenv  # noqa: F401  (first: OMP_WAIT_POLICY before torch loads)

import argparse
import os
import statistics
import sys
import time


def measure(n_runners: int, args: argparse.Namespace) -> dict[str, float]:
    from ray.rllib.execution.rollout_ops import synchronous_parallel_sample

    from shockenv.agents.rllib import load_rllib_config
    from shockenv.agents.rllib.train import build_algorithm_config

    overrides = [f"env_runners.num_env_runners={n_runners}", f"env_runners.num_envs_per_env_runner={args.envs_per_runner}",
                 "env_runners.rollout_fragment_length=null", f"training.train_batch_size_per_learner={args.batch}",
                 f"env_runners.vectorize={args.vectorize}"]
    if args.fidelity:
        overrides.append(f"env_kwargs.fidelity={args.fidelity}")
    cfg = load_rllib_config(algo="ppo", overrides=overrides)
    algo = build_algorithm_config(cfg).build_algo()
    try:
        def sample() -> tuple[int, float]:
            t0 = time.perf_counter()
            episodes = synchronous_parallel_sample(worker_set=algo.env_runner_group, max_env_steps=args.batch,
                                                   _uses_new_env_runners=True, _return_metrics=True)[0]
            return sum(len(e) for e in episodes), time.perf_counter() - t0

        sample()  # warm-up: compile or load the step, build the connectors
        rates = []
        for _ in range(args.rounds):
            steps, secs = sample()
            rates.append(steps / secs)
        train_rate = float("nan")
        if args.train_iterations:
            algo.train()  # warm-up of the learner
            t0, s0 = time.perf_counter(), None
            for _ in range(args.train_iterations):
                r = algo.train()
                s0 = r["num_env_steps_sampled_lifetime"] if s0 is None else s0
            steps_all = r["num_env_steps_sampled_lifetime"]
            # steps of the timed iterations: lifetime after them minus before the first one
            first = s0 - args.batch
            train_rate = (steps_all - first) / (time.perf_counter() - t0)
        return {"median": statistics.median(rates), "min": min(rates), "max": max(rates), "train": train_rate}
    finally:
        algo.stop()


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--runners", type=int, nargs="+", default=[0, 1, 2])
    p.add_argument("--envs-per-runner", type=int, default=8)
    p.add_argument("--batch", type=int, default=4096, help="env steps per sample call (over all runners)")
    p.add_argument("--rounds", type=int, default=5)
    p.add_argument("--train-iterations", type=int, default=2, help="timed Algorithm.train() calls (0: skip)")
    p.add_argument("--vectorize", choices=("vector_entry_point", "sync"), default="vector_entry_point")
    p.add_argument("--fidelity", choices=("full", "reduced"), default=None)
    p.add_argument("--num-cpus", type=int, default=None, help="CPUs of the local Ray instance (default: the machine's)")
    args = p.parse_args(argv)

    import ray

    cpus = args.num_cpus or os.cpu_count() or 1
    ray.init(num_cpus=max(cpus, max(args.runners)), include_dashboard=False, log_to_driver=False,
             runtime_env={"env_vars": {"NUMBA_NUM_THREADS": "1", "OMP_WAIT_POLICY": "PASSIVE"}})
    import numba
    import torch

    numba.set_num_threads(1)
    torch.set_num_threads(1)
    rows = []
    try:
        for n in args.runners:
            print(f"measuring {n} env runner(s) ...", file=sys.stderr, flush=True)
            rows.append((n, measure(n, args)))
    finally:
        ray.shutdown()
    base = rows[0][1]["median"]
    print(f"RLlib {ray.__version__} PPO sampling on {os.cpu_count()} CPUs: {args.envs_per_runner} cars per runner "
          f"({args.vectorize}), {args.batch} env steps per sample call, median of {args.rounds} calls")
    print(f"{'env runners':>11} | {'sampling env steps/s':>20} | {'min - max':>17} | {'vs first':>8} | "
          f"{'train() env steps/s':>19}")
    print(f"{'-' * 11}-|-{'-' * 20}-|-{'-' * 17}-|-{'-' * 8}-|-{'-' * 19}")
    for n, m in rows:
        print(f"{n:>11} | {m['median']:>20.0f} | {m['min']:>7.0f} - {m['max']:>7.0f} | {m['median'] / base:>7.2f}x | "
              f"{m['train']:>19.0f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
