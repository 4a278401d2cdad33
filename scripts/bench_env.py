"""Steps per second of MonoShock-v0: the single env and the batched vector env.

    python scripts/bench_env.py              # 5 s per measurement
    python scripts/bench_env.py --quick      # 1 s per measurement, shorter warm-up
    python scripts/bench_env.py --seconds 10 --sizes 1 16 64 256 1024

or from Python: ``from bench_env import run; rows = run(seconds=2.0)``.

What is measured
* ``single``: ``gymnasium.make("MonoShock-v0")`` (with its TimeLimit / OrderEnforcing /
  PassiveEnvChecker wrappers), full and reduced fidelity, 200 Hz control, 20 physics substeps.
  It runs in a **child process** with ``NUMBA_NUM_THREADS=1`` (and one BLAS/OpenMP thread), so
  it is a one-core figure even though the single env's kernel is serial anyway; the child is
  started before the vector part, so the two never compete for the cores.
* ``vector``: ``gymnasium.make_vec(..., vectorization_mode="vector_entry_point")``, full
  fidelity, N cars stepped in one compiled call in parallel over all cores numba uses
  (``NUMBA_NUM_THREADS``, default: every core). Steps/s counts env steps (N per call); the
  autoreset steps (1 in 2001) are counted too.

Each measurement creates its env, warms up (kernel compilation or cache load, first steps),
then steps for a fixed wall time. Random actions are drawn before the timed loop; the single
env resets on truncation inside the timed loop, the vector env autoresets itself.

Shared machines: with numba's OpenMP layer (GNU libgomp) and its default spin-waiting, other
processes on the cores slow the parallel vector env down by up to two orders of magnitude at
small N (the worker threads spin while the main thread runs the Python part of the step);
``import shockenv`` therefore sets ``OMP_WAIT_POLICY=PASSIVE`` unless it is already set. The
footer prints the layer, the policy and the load average.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from typing import Sequence

import numpy as np

DEFAULT_SIZES = (1, 16, 64, 256)
N_PREDRAWN = 4096  # actions drawn before the timed loop (cycled)


def _load() -> str:
    try:
        return "/".join(f"{x:.2f}" for x in os.getloadavg())
    except OSError:
        return "n/a"


def _threads_env() -> dict[str, str]:
    env = dict(os.environ)
    for var in ("NUMBA_NUM_THREADS", "OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
        env[var] = "1"
    return env


def measure_single(fidelity: str, seconds: float, warmup_s: float, seed: int = 0) -> dict:
    """Steps/s of one wrapped ``MonoShock-v0`` in this process."""
    import gymnasium as gym

    import shockenv  # noqa: F401

    env = gym.make("MonoShock-v0", fidelity=fidelity)
    env.reset(seed=seed)
    actions = np.random.default_rng(seed).uniform(-1.0, 1.0, (N_PREDRAWN, *env.action_space.shape)) \
        .astype(np.float32)
    step, reset = env.step, env.reset

    def loop(duration: float) -> tuple[int, float]:
        n, k = 0, 0
        t0 = time.perf_counter()
        deadline = t0 + duration
        while True:
            for _ in range(64):
                _, _, terminated, truncated, _ = step(actions[k])
                k = k + 1 if k + 1 < N_PREDRAWN else 0
                if terminated or truncated:
                    reset()
            n += 64
            t = time.perf_counter()
            if t >= deadline:
                return n, t - t0

    loop(warmup_s)
    n, dt = loop(seconds)
    env.close()
    return {"mode": "single", "fidelity": fidelity, "num_envs": 1, "steps": n, "seconds": dt,
            "steps_per_s": n / dt, "threads": 1}


def measure_vector(num_envs: int, seconds: float, warmup_s: float, fidelity: str = "full", seed: int = 0) -> dict:
    """Env steps/s of ``MonoShockVectorEnv`` with ``num_envs`` cars in this process."""
    import gymnasium as gym
    import numba

    import shockenv  # noqa: F401

    venv = gym.make_vec("MonoShock-v0", num_envs=num_envs, vectorization_mode="vector_entry_point",
                        fidelity=fidelity)
    venv.reset(seed=seed)
    n_pre = max(16, min(N_PREDRAWN, (1 << 22) // (num_envs * venv.single_action_space.shape[0])))
    actions = np.random.default_rng(seed).uniform(-1.0, 1.0, (n_pre, *venv.action_space.shape)).astype(np.float32)
    step = venv.step

    def loop(duration: float) -> tuple[int, float]:
        calls, k = 0, 0
        t0 = time.perf_counter()
        deadline = t0 + duration
        while True:
            step(actions[k])
            k = k + 1 if k + 1 < n_pre else 0
            calls += 1
            t = time.perf_counter()
            if t >= deadline:
                return calls, t - t0

    loop(warmup_s)
    calls, dt = loop(seconds)
    venv.close()
    try:
        layer = numba.threading_layer()
    except ValueError:  # no parallel launch yet (N = 1 runs the serial kernel)
        layer = "-"
    return {"mode": "vector", "fidelity": fidelity, "num_envs": num_envs, "steps": calls * num_envs, "seconds": dt,
            "steps_per_s": calls * num_envs / dt, "threads": numba.config.NUMBA_NUM_THREADS, "layer": layer}


def _single_in_child(fidelities: Sequence[str], seconds: float, warmup_s: float) -> list[dict]:
    """The single-env measurements in a child process pinned to one numba thread."""
    cmd = [sys.executable, os.path.abspath(__file__), "--_single-worker", ",".join(fidelities),
           "--seconds", repr(seconds), "--warmup", repr(warmup_s)]
    res = subprocess.run(cmd, env=_threads_env(), capture_output=True, text=True, check=False)
    if res.returncode != 0:
        raise RuntimeError(f"single-env benchmark failed:\n{res.stderr}")
    return json.loads(res.stdout.strip().splitlines()[-1])


def run(seconds: float = 5.0, sizes: Sequence[int] = DEFAULT_SIZES, fidelities: Sequence[str] = ("full", "reduced"),
        warmup_s: float | None = None, single_in_subprocess: bool = True, verbose: bool = False) -> list[dict]:
    """All measurements, one dict each (mode, fidelity, num_envs, steps, seconds, steps_per_s, threads).

    The single env is measured first (in a one-thread child process unless
    ``single_in_subprocess=False``, then in this process), the vector env afterwards.
    """
    if warmup_s is None:
        warmup_s = min(2.0, max(0.3, 0.3 * seconds))
    rows: list[dict] = []
    if fidelities:
        if single_in_subprocess:
            rows += _single_in_child(fidelities, seconds, warmup_s)
        else:
            rows += [measure_single(f, seconds, warmup_s) for f in fidelities]
        if verbose:
            for r in rows:
                print(f"  single {r['fidelity']}: {r['steps_per_s']:.0f} steps/s", flush=True)
    for n in sizes:
        rows.append(measure_vector(int(n), seconds, warmup_s))
        if verbose:
            print(f"  vector N={n}: {rows[-1]['steps_per_s']:.0f} steps/s", flush=True)
    return rows


def format_table(rows: Sequence[dict]) -> str:
    lines = [f"{'env':<8}{'fidelity':<10}{'N':>6}{'threads':>9}{'steps/s':>12}{'us/step':>10}{'steps':>10}{'s':>7}",
             "-" * 72]
    for r in rows:
        lines.append(f"{r['mode']:<8}{r['fidelity']:<10}{r['num_envs']:>6}{r['threads']:>9}{r['steps_per_s']:>12,.0f}"
                     f"{1e6 / r['steps_per_s']:>10.1f}{r['steps']:>10}{r['seconds']:>7.2f}")
    single = next((r for r in rows if r["mode"] == "single" and r["fidelity"] == "full"), None)
    vec = {r["num_envs"]: r for r in rows if r["mode"] == "vector"}
    if single is not None:
        lines.append("")
        for n in sorted(vec):
            lines.append(f"vector N={n} / single (full): {vec[n]['steps_per_s'] / single['steps_per_s']:.2f}x")
    return "\n".join(lines)


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seconds", type=float, default=None, help="wall time per measurement (default 5, quick 1)")
    ap.add_argument("--warmup", type=float, default=None, help="warm-up wall time per measurement")
    ap.add_argument("--quick", action="store_true", help="short run: 1 s per measurement, 0.3 s warm-up")
    ap.add_argument("--sizes", type=int, nargs="+", default=list(DEFAULT_SIZES), help="vector env sizes N")
    ap.add_argument("--in-process", action="store_true",
                    help="measure the single env in this process (before the vector part) instead of a child")
    ap.add_argument("--json", action="store_true", help="print the rows as JSON instead of a table")
    ap.add_argument("--_single-worker", dest="single_worker", default=None, help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    seconds = args.seconds if args.seconds is not None else (1.0 if args.quick else 5.0)
    warmup = args.warmup if args.warmup is not None else (0.3 if args.quick else None)

    if args.single_worker is not None:  # child: single-env measurements, JSON on the last line
        w = warmup if warmup is not None else min(2.0, max(0.3, 0.3 * seconds))
        print(json.dumps([measure_single(f, seconds, w) for f in args.single_worker.split(",")]))
        return 0

    import numba

    print(f"MonoShock-v0 benchmark: {seconds:g} s per measurement, {os.cpu_count()} cores, "
          f"numba {numba.__version__} ({numba.config.NUMBA_NUM_THREADS} threads for the vector env), "
          f"single env {'in this process' if args.in_process else 'in a 1-thread child process'}; "
          f"load average {_load()}", flush=True)
    rows = run(seconds=seconds, sizes=args.sizes, warmup_s=warmup, single_in_subprocess=not args.in_process,
               verbose=not args.json)
    if args.json:
        print(json.dumps(rows, indent=1))
    else:
        print()
        print(format_table(rows))
        layers = sorted({r["layer"] for r in rows if r.get("layer", "-") != "-"})
        print(f"numba threading layer: {', '.join(layers) or '-'}; OMP_WAIT_POLICY="
              f"{os.environ.get('OMP_WAIT_POLICY', '(unset)')}; load average after: {_load()} "
              f"(other processes on the cores distort the figures)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
