"""Steps per second of MonoShock-v0 (single env, batched vector env) against MuJoCo's HalfCheetah-v5.

    python scripts/bench_env.py              # 5 s per measurement
    python scripts/bench_env.py --quick      # 1 s per measurement, shorter warm-up
    python scripts/bench_env.py --seconds 10 --sizes 1 16 64 256 1024
    pip install -e ".[bench]"                # gymnasium[mujoco]: HalfCheetah-v5 in the same run

or from Python: ``from bench_env import run; rows = run(seconds=2.0)``.

What is measured
* ``single``: ``gymnasium.make("MonoShock-v0")`` (with its TimeLimit / OrderEnforcing /
  PassiveEnvChecker wrappers), full and reduced fidelity, 200 Hz control, 20 physics substeps.
  It runs in a **child process** with ``NUMBA_NUM_THREADS=1`` (and one BLAS/OpenMP thread), so
  it is a one-core figure even though the single env's kernel is serial anyway; the child is
  started before the vector part, so the two never compete for the cores.
* ``halfcheetah``: ``gymnasium.make("HalfCheetah-v5")`` (MuJoCo, with the same wrappers) in
  the same one-thread child, when ``mujoco`` is installed (the ``bench`` extra); the reference
  of the ratios below. The single envs and HalfCheetah take turns in five rounds (each warmed
  up first), so a change of the machine's load during the run falls on all of them.
* ``vector``: ``gymnasium.make_vec(..., vectorization_mode="vector_entry_point")``, full
  fidelity, N cars stepped in one compiled call in parallel over all cores numba uses
  (``NUMBA_NUM_THREADS``, default: every core). Steps/s counts env steps (N per call); the
  autoreset steps (1 in 2001) are counted too.
* ``import order``: the vector env at the largest N in child processes that import ``torch``
  before ``shockenv`` and the other way round (alternating, best of ``--order-repeats``), when
  torch is installed: the threading choice must not depend on it (``shockenv/__init__.py``).

Ratios (same run): single full / HalfCheetah, vector N / HalfCheetah, reduced / full (single),
torch-first / shockenv-first. The issue 11 targets are printed beside them.

Each measurement creates its env, warms up (kernel compilation or cache load, first steps),
then steps for a fixed wall time. Random actions are drawn before the timed loop; the single
env resets on truncation inside the timed loop, the vector env autoresets itself.

Shared machines: with numba's OpenMP layer (GNU libgomp) and its default spin-waiting, other
processes on the cores slow the parallel vector env down by up to two orders of magnitude at
small N, and ``OMP_WAIT_POLICY`` only reaches a runtime loaded after it is set (torch loads its
own at import). ``import shockenv`` therefore prefers numba's ``tbb`` layer (a dependency on
x86-64) or its ``workqueue`` (blocking idle workers, no OpenMP) unless ``NUMBA_THREADING_LAYER``
is set. The footer prints the layer, the policy and the load average; compare ratios, not
absolute figures.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from typing import Sequence

import numpy as np

DEFAULT_SIZES = (1, 16, 64, 256)
N_PREDRAWN = 4096  # actions drawn before the timed loop (cycled)
#: EnvConfig overrides ("key=value") for every MonoShock-v0 measured (--override; children inherit them)
OVERRIDES: list[str] = [o for o in os.environ.get("SHOCKENV_BENCH_OVERRIDES", "").split(";") if o]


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


def has_mujoco() -> bool:
    try:
        import gymnasium.envs.mujoco  # noqa: F401  (needs mujoco and imageio)
        import mujoco  # noqa: F401
    except ImportError:
        return False
    return True


def has_torch() -> bool:
    import importlib.util

    return importlib.util.find_spec("torch") is not None


#: the single-env measurements take turns in this many rounds (``measure_singles``)
SINGLE_ROUNDS = 5


def _single_stepper(fidelity: str, seed: int = 0):
    """A wrapped ``MonoShock-v0`` (``fidelity`` "full" or "reduced") or ``HalfCheetah-v5``
    (``fidelity="halfcheetah"``) and ``loop(duration) -> (steps, wall s)`` stepping it; then ``close``."""
    import gymnasium as gym

    import shockenv  # noqa: F401

    if fidelity == "halfcheetah":
        import warnings

        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # MuJoCo's deprecation notes on the model file
            env = gym.make("HalfCheetah-v5")
    else:
        env = gym.make("MonoShock-v0", fidelity=fidelity, overrides=OVERRIDES)
    env.reset(seed=seed)
    actions = np.random.default_rng(seed).uniform(-1.0, 1.0, (N_PREDRAWN, *env.action_space.shape)) \
        .astype(np.float32)
    step, reset = env.step, env.reset
    k = 0  # the next predrawn action, carried from round to round

    def loop(duration: float) -> tuple[int, float]:
        nonlocal k
        n = 0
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

    return loop, env.close


def measure_singles(fidelities: Sequence[str], seconds: float, warmup_s: float, seed: int = 0,
                    rounds: int = SINGLE_ROUNDS) -> list[dict]:
    """Steps/s of each single env of ``fidelities`` ("full", "reduced", "halfcheetah") in this
    process. After each one's warm-up they take turns, ``seconds / rounds`` each per round, so a
    change in the machine's load over the run touches all of them alike and their ratios hold."""
    steppers = {f: _single_stepper(f, seed) for f in fidelities}
    for loop, _ in steppers.values():
        loop(warmup_s)
    total = {f: [0, 0.0, 0.0] for f in fidelities}  # steps, wall s, CPU s
    for _ in range(rounds):
        for f, (loop, _) in steppers.items():
            c0 = time.process_time()
            n, dt = loop(seconds / rounds)
            acc = total[f]
            acc[0] += n
            acc[1] += dt
            acc[2] += time.process_time() - c0
    rows = []
    for f, (_, close) in steppers.items():
        close()
        n, dt, cpu = total[f]
        rows.append({"mode": "mujoco" if f == "halfcheetah" else "single", "fidelity": f, "num_envs": 1, "steps": n,
                     "seconds": dt, "steps_per_s": n / dt, "threads": 1, "cpu_s": cpu, "steps_per_cpu_s": n / cpu})
    return rows


def _learner(num_envs: int, n_obs: int):
    """A PPO-sized torch learner sharing the process: a policy forward on the batch of
    observations after every env step, a training step on 2048 samples every 4th (``learner``)."""
    import torch

    net = torch.nn.Sequential(torch.nn.Linear(n_obs, 256), torch.nn.Tanh(), torch.nn.Linear(256, 256),
                              torch.nn.Tanh(), torch.nn.Linear(256, 2))
    opt = torch.optim.Adam(net.parameters())
    batch, obs = torch.randn(2048, n_obs), torch.zeros(num_envs, n_obs)
    count = [0]

    def work() -> None:
        with torch.no_grad():
            net(obs)
        count[0] += 1
        if count[0] % 4 == 0:
            loss = net(batch).pow(2).mean()
            opt.zero_grad()
            loss.backward()
            opt.step()
    return work


def measure_vector(num_envs: int, seconds: float, warmup_s: float, fidelity: str = "full", seed: int = 0,
                   learner: bool = False) -> dict:
    """Env steps/s of ``MonoShockVectorEnv`` with ``num_envs`` cars in this process; with
    ``learner`` a torch learner runs between the steps (``_learner``) and only the env steps'
    own time counts (the learner's share: ``wall_steps_per_s``)."""
    import gymnasium as gym
    import numba

    import shockenv  # noqa: F401

    venv = gym.make_vec("MonoShock-v0", num_envs=num_envs, vectorization_mode="vector_entry_point",
                        fidelity=fidelity, overrides=OVERRIDES)
    venv.reset(seed=seed)
    n_pre = max(16, min(N_PREDRAWN, (1 << 22) // (num_envs * venv.single_action_space.shape[0])))
    actions = np.random.default_rng(seed).uniform(-1.0, 1.0, (n_pre, *venv.action_space.shape)).astype(np.float32)
    step = venv.step
    work = _learner(num_envs, venv.single_observation_space.shape[0]) if learner else None
    env_time = [0.0]

    def loop(duration: float) -> tuple[int, float]:
        calls, k = 0, 0
        t0 = time.perf_counter()
        deadline = t0 + duration
        env_time[0] = 0.0
        while True:
            ts = time.perf_counter()
            step(actions[k])
            t = time.perf_counter()
            env_time[0] += t - ts
            k = k + 1 if k + 1 < n_pre else 0
            calls += 1
            if work is not None:
                work()
                t = time.perf_counter()
            if t >= deadline:
                return calls, t - t0

    loop(warmup_s)
    c0 = time.process_time()
    calls, wall = loop(seconds)
    cpu = time.process_time() - c0
    dt = env_time[0] if learner else wall
    venv.close()
    try:
        layer = numba.threading_layer()
    except ValueError:  # no parallel launch yet (N = 1 runs the serial kernel)
        layer = "-"
    return {"mode": "vector", "fidelity": fidelity, "num_envs": num_envs, "steps": calls * num_envs, "seconds": dt,
            "steps_per_s": calls * num_envs / dt, "threads": numba.config.NUMBA_NUM_THREADS, "layer": layer,
            "cpu_s": cpu, "steps_per_cpu_s": calls * num_envs / cpu, "wall_steps_per_s": calls * num_envs / wall}


def _vector_in_child(num_envs: int, first: str, seconds: float, warmup_s: float, learner: bool = False) -> dict:
    """The vector env in a child process that imports ``first`` ("torch" or "shockenv") first."""
    cmd = [sys.executable, os.path.abspath(__file__), "--_vector-worker", f"{num_envs},{first}",
           "--seconds", repr(seconds), "--warmup", repr(warmup_s)] + (["--learner"] if learner else [])
    env = dict(os.environ)
    if env.get("NUMBA_THREADING_LAYER_PRIORITY") == "tbb workqueue omp":  # set by this process's shockenv:
        del env["NUMBA_THREADING_LAYER_PRIORITY"]  # let the child's own import choose, in its order
    res = subprocess.run(cmd, env=env, capture_output=True, text=True, check=False)
    if res.returncode != 0:
        raise RuntimeError(f"vector-env benchmark ({first} first) failed:\n{res.stderr}")
    row = json.loads(res.stdout.strip().splitlines()[-1])
    row["mode"] = f"{first}-first"
    return row


def import_order(num_envs: int, seconds: float, warmup_s: float, repeats: int = 2, learner: bool = False) -> list[dict]:
    """Best-of-``repeats`` vector-env rows with torch imported first and shockenv first, alternating."""
    best: dict[str, dict] = {}
    for _ in range(repeats):
        for first in ("shockenv", "torch"):
            row = _vector_in_child(num_envs, first, seconds, warmup_s, learner)
            if first not in best or row["steps_per_s"] > best[first]["steps_per_s"]:
                best[first] = row
    return [best["shockenv"], best["torch"]]


def _single_in_child(fidelities: Sequence[str], seconds: float, warmup_s: float) -> list[dict]:
    """The single-env measurements in a child process pinned to one numba thread."""
    cmd = [sys.executable, os.path.abspath(__file__), "--_single-worker", ",".join(fidelities),
           "--seconds", repr(seconds), "--warmup", repr(warmup_s)]
    # MuJoCo writes its warnings to MUJOCO_LOG.TXT in the working folder: keep it out of the checkout
    res = subprocess.run(cmd, env=_threads_env(), capture_output=True, text=True, check=False,
                         cwd=tempfile.gettempdir())
    if res.returncode != 0:
        raise RuntimeError(f"single-env benchmark failed:\n{res.stderr}")
    return json.loads(res.stdout.strip().splitlines()[-1])


def run(seconds: float = 5.0, sizes: Sequence[int] = DEFAULT_SIZES, fidelities: Sequence[str] = ("full", "reduced"),
        warmup_s: float | None = None, single_in_subprocess: bool = True, verbose: bool = False,
        halfcheetah: bool | None = None, order_repeats: int = 2, learner: bool = False) -> list[dict]:
    """All measurements, one dict each (mode, fidelity, num_envs, steps, seconds, steps_per_s, threads).

    The single env is measured first (in a one-thread child process unless
    ``single_in_subprocess=False``, then in this process), with HalfCheetah-v5 after it
    (``halfcheetah``: default when mujoco is installed), the vector env afterwards, then the
    import-order pair at the largest size (``order_repeats`` > 0 and torch installed).
    """
    if warmup_s is None:
        warmup_s = min(2.0, max(0.3, 0.3 * seconds))
    if halfcheetah is None:
        halfcheetah = has_mujoco()
    fidelities = tuple(fidelities) + (("halfcheetah",) if halfcheetah else ())
    rows: list[dict] = []
    if fidelities:
        if single_in_subprocess:
            rows += _single_in_child(fidelities, seconds, warmup_s)
        else:
            rows += measure_singles(fidelities, seconds, warmup_s)
        if verbose:
            for r in rows:
                print(f"  {r['mode']} {r['fidelity']}: {r['steps_per_s']:.0f} steps/s", flush=True)
    for n in sizes:
        rows.append(measure_vector(int(n), seconds, warmup_s))
        if verbose:
            print(f"  vector N={n}: {rows[-1]['steps_per_s']:.0f} steps/s", flush=True)
    if sizes and order_repeats > 0 and has_torch():
        pair = import_order(int(max(sizes)), seconds, warmup_s, order_repeats, learner)
        rows += pair
        if verbose:
            for r in pair:
                extra = f" (with the learner: {r['wall_steps_per_s']:.0f} steps/s wall)" if learner else ""
                print(f"  vector N={r['num_envs']}, {r['mode']}: {r['steps_per_s']:.0f} steps/s{extra}", flush=True)
    return rows


def ratios(rows: Sequence[dict], cpu: bool = False) -> list[tuple[str, float, str]]:
    """(what, ratio, issue 11 target) of the rows of one run. ``cpu``: on the CPU-time basis
    (steps per CPU second of the process, all its threads; a vector env's figure times its
    threads), which other processes on the cores distort far less than wall time; a spinning
    worker still counts, as CPU time."""
    key = "steps_per_cpu_s" if cpu else "steps_per_s"
    rows = [dict(r, steps_per_s=r[key] * (r["threads"] if cpu and r["mode"] != "single" and r["mode"] != "mujoco"
                                          else 1)) for r in rows]
    single = {r["fidelity"]: r for r in rows if r["mode"] == "single"}
    cheetah = next((r for r in rows if r["mode"] == "mujoco"), None)
    vec = {r["num_envs"]: r for r in rows if r["mode"] == "vector"}
    order = {r["mode"]: r for r in rows if r["mode"].endswith("-first")}
    out = []
    if cheetah is not None and "full" in single:
        out.append(("single full / HalfCheetah-v5 (one core)", single["full"]["steps_per_s"] / cheetah["steps_per_s"],
                    ">= 1.0"))
    if cheetah is not None and "reduced" in single:
        out.append(("single reduced / HalfCheetah-v5 (one core)",
                    single["reduced"]["steps_per_s"] / cheetah["steps_per_s"], ""))
    if cheetah is not None:
        for n in sorted(vec):
            out.append((f"vector N={n} ({vec[n]['threads']} threads) / HalfCheetah-v5 (one core)",
                        vec[n]["steps_per_s"] / cheetah["steps_per_s"], ">= 5 at N=256, 2 cores" if n == 256 else ""))
    if "full" in single and "reduced" in single:
        out.append(("single reduced / single full", single["reduced"]["steps_per_s"] / single["full"]["steps_per_s"],
                    ">= 1.5"))
    if len(order) == 2:
        out.append((f"vector N={order['torch-first']['num_envs']}: torch imported first / shockenv first",
                    order["torch-first"]["steps_per_s"] / order["shockenv-first"]["steps_per_s"], "0.8 .. 1.25"))
    return out


def format_table(rows: Sequence[dict]) -> str:
    lines = [f"{'env':<16}{'fidelity':<12}{'N':>6}{'threads':>9}{'steps/s':>12}{'us/step':>10}{'steps':>10}{'s':>7}",
             "-" * 82]
    for r in rows:
        lines.append(f"{r['mode']:<16}{r['fidelity']:<12}{r['num_envs']:>6}{r['threads']:>9}{r['steps_per_s']:>12,.0f}"
                     f"{1e6 / r['steps_per_s']:>10.1f}{r['steps']:>10}{r['seconds']:>7.2f}")
    single = next((r for r in rows if r["mode"] == "single" and r["fidelity"] == "full"), None)
    vec = {r["num_envs"]: r for r in rows if r["mode"] == "vector"}
    if single is not None:
        lines.append("")
        for n in sorted(vec):
            lines.append(f"vector N={n} / single (full): {vec[n]['steps_per_s'] / single['steps_per_s']:.2f}x")
    rat, rat_cpu = ratios(rows), ratios(rows, cpu=True)
    if rat:
        lines += ["", f"ratios (this run): {'wall time':>50}{'CPU time':>11}   issue 11 target"]
        for (what, value, target), (_, value_cpu, _) in zip(rat, rat_cpu):
            lines.append(f"  {what:<62}{value:>7.2f}x{value_cpu:>10.2f}x   {target}")
        lines.append("  (CPU time: steps per CPU second of the process, a vector env's times its threads; "
                     "robust to a busy machine)")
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
    ap.add_argument("--no-halfcheetah", action="store_true", help="skip HalfCheetah-v5 (default: run it if mujoco "
                    "is installed)")
    ap.add_argument("--override", action="append", default=[], metavar="KEY=VALUE",
                    help="EnvConfig override for every MonoShock-v0 measured (repeatable), e.g. solver_mode=fixed")
    ap.add_argument("--order-repeats", type=int, default=2,
                    help="torch-first / shockenv-first vector runs per order (0: skip; needs torch)")
    ap.add_argument("--_single-worker", dest="single_worker", default=None, help=argparse.SUPPRESS)
    ap.add_argument("--learner", action="store_true", help="in the import-order pair, run a torch learner "
                    "between the env steps (env steps/s counts the env's own time; the wall figure is printed)")
    ap.add_argument("--_vector-worker", dest="vector_worker", default=None, help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    seconds = args.seconds if args.seconds is not None else (1.0 if args.quick else 5.0)
    if args.override:
        OVERRIDES[:] = args.override
        os.environ["SHOCKENV_BENCH_OVERRIDES"] = ";".join(args.override)  # for the child processes
    warmup = args.warmup if args.warmup is not None else (0.3 if args.quick else None)

    if args.single_worker is not None:  # child: single-env measurements, JSON on the last line
        w = warmup if warmup is not None else min(2.0, max(0.3, 0.3 * seconds))
        print(json.dumps(measure_singles(args.single_worker.split(","), seconds, w)))
        return 0
    if args.vector_worker is not None:  # child: one vector-env measurement after importing `first` first
        n, first = args.vector_worker.split(",")
        if first == "torch":
            import torch  # noqa: F401
        import shockenv  # noqa: F401
        import torch  # noqa: F401,F811
        w = warmup if warmup is not None else min(2.0, max(0.3, 0.3 * seconds))
        print(json.dumps(measure_vector(int(n), seconds, w, learner=args.learner)))
        return 0

    import numba

    print(f"MonoShock-v0 benchmark: {seconds:g} s per measurement, {os.cpu_count()} cores, "
          f"numba {numba.__version__} ({numba.config.NUMBA_NUM_THREADS} threads for the vector env), "
          f"single env {'in this process' if args.in_process else 'in a 1-thread child process'}; "
          f"overrides {OVERRIDES or 'none'}; "
          f"load average {_load()}", flush=True)
    rows = run(seconds=seconds, sizes=args.sizes, warmup_s=warmup, single_in_subprocess=not args.in_process,
               verbose=not args.json, halfcheetah=False if args.no_halfcheetah else None,
               order_repeats=args.order_repeats, learner=args.learner)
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
