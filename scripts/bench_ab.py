"""Steps per CPU second of MonoShock-v0 at another git revision against the working tree, in turns.

    python scripts/bench_ab.py df7965c                  # full fidelity, 20 rounds of 1000 steps
    python scripts/bench_ab.py HEAD~3 --fidelity reduced --rounds 40
    python scripts/bench_ab.py df7965c --override solver_mode=fixed
    python scripts/bench_ab.py HEAD --tree-override solver_jacobian_reuse=16   # a setting HEAD lacks

On a shared machine two runs of the same code can differ by 10-20 %, so a speed-up is measured
here as a ratio of paired rounds: the revision's package (``git archive`` into a temporary folder)
and the working tree's each run in a child process of its own (one numba thread, one BLAS thread)
that builds ``gymnasium.make("MonoShock-v0")`` with its kernels loaded from numba's cache (a
child before it compiled them), warms up, and then steps it for one round whenever the parent
asks. The children take turns (the order alternating each round), so a change of the machine's
load falls on both; each round resets the env with the round's seed and steps it with the same
random actions. Printed: each side's median CPU time per step and
the median ratio revision / working tree of the rounds, with its quartiles.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tarfile
import tempfile
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]


def worker(fidelity: str, overrides: list[str], steps: int) -> None:
    """Child: build the env, warm up, then one timed round per line on stdin (the line is the
    round's seed); each answer is a JSON line with the CPU time per step [us]."""
    import time

    import gymnasium as gym

    import shockenv

    env = gym.make("MonoShock-v0", fidelity=fidelity, overrides=list(overrides))
    actions = np.random.default_rng(0).uniform(-1.0, 1.0, (steps,) + env.action_space.shape)
    actions = actions.astype(env.action_space.dtype)
    env.reset(seed=0)
    for a in actions[: min(steps, 300)]:
        env.step(a)
    print(json.dumps({"ready": shockenv.__file__}), flush=True)
    for line in sys.stdin:
        env.reset(seed=int(line))
        t0 = time.process_time()
        for a in actions:
            _, _, _, truncated, _ = env.step(a)
            if truncated:
                env.reset()
        print(json.dumps({"us": (time.process_time() - t0) / steps * 1e6}), flush=True)


def export(rev: str, into: Path) -> Path:
    """The ``shockenv`` package of ``rev`` under ``into`` (the folder to put on ``PYTHONPATH``)."""
    archive = into / "rev.tar"
    with archive.open("wb") as out:
        subprocess.run(["git", "-C", str(REPO), "archive", rev, "shockenv"], stdout=out, check=True)
    with tarfile.open(archive) as tar:
        tar.extractall(into, filter="data")
    return into


def answer(child: subprocess.Popen) -> dict:
    """The child's next JSON line (anything else it prints is skipped)."""
    while True:
        line = child.stdout.readline()
        if not line:
            raise RuntimeError(f"a benchmark child exited (code {child.wait()})")
        if line.startswith("{"):
            return json.loads(line)


def start(tree: Path, args: argparse.Namespace, extra: list[str] = ()) -> subprocess.Popen:
    """The measuring child of the package in ``tree``, ready. A first child compiles the kernels
    into numba's cache and exits, so the measured one loads them from there, as every run after
    a user's first does (a kernel loaded from the cache ran up to 1.2x slower than the same
    kernel right after compiling before the loop vectorizer was switched off, shockenv._jit:
    timing one side fresh and the other cached measured the cache, not the change). ``extra``:
    overrides for this side alone, after ``--override``."""
    warm_up = _child(tree, args, extra)
    warm_up.stdin.close()
    warm_up.wait()
    return _child(tree, args, extra)


def _child(tree: Path, args: argparse.Namespace, extra: list[str]) -> subprocess.Popen:
    env = dict(os.environ, PYTHONPATH=str(tree), NUMBA_NUM_THREADS="1", OMP_NUM_THREADS="1",
               OPENBLAS_NUM_THREADS="1", MKL_NUM_THREADS="1")
    cmd = [sys.executable, str(Path(__file__).resolve()), "--_worker", "--fidelity", args.fidelity,
           "--steps", str(args.steps)] + [f"--override={o}" for o in [*args.override, *extra]]
    child = subprocess.Popen(cmd, env=env, cwd=tempfile.gettempdir(), stdin=subprocess.PIPE,
                             stdout=subprocess.PIPE, text=True)
    ready = answer(child)
    if not Path(ready["ready"]).resolve().is_relative_to(tree.resolve()):
        raise RuntimeError(f"the child imported {ready['ready']}, not the package in {tree}")
    return child


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("rev", nargs="?", default="HEAD", help="git revision to compare with the working tree")
    ap.add_argument("--fidelity", choices=("full", "reduced"), default="full")
    ap.add_argument("--rounds", type=int, default=20)
    ap.add_argument("--steps", type=int, default=1000, help="env steps per round")
    ap.add_argument("--override", action="append", default=[], metavar="KEY=VALUE",
                    help="EnvConfig override for both sides, e.g. solver_mode=fixed")
    ap.add_argument("--tree-override", action="append", default=[], metavar="KEY=VALUE",
                    help="EnvConfig override for the working tree alone (a setting the revision lacks)")
    ap.add_argument("--_worker", dest="worker", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.worker:
        worker(args.fidelity, args.override, args.steps)
        return 0
    if args.rounds < 1 or args.steps < 1:
        ap.error("--rounds and --steps must be >= 1")
    with tempfile.TemporaryDirectory(prefix="shockenv-ab-") as tmp:
        sides = {args.rev: start(export(args.rev, Path(tmp)), args),
                 "working tree": start(REPO, args, args.tree_override)}
        times: dict[str, list[float]] = {name: [] for name in sides}
        try:
            for k in range(args.rounds):
                order = list(sides) if k % 2 == 0 else list(sides)[::-1]
                for name in order:
                    sides[name].stdin.write(f"{k}\n")
                    sides[name].stdin.flush()
                    times[name].append(answer(sides[name])["us"])
        finally:
            for child in sides.values():
                child.stdin.close()
                child.wait()
    old, new = np.array(times[args.rev]), np.array(times["working tree"])
    ratio = old / new
    q1, q2, q3 = np.percentile(ratio, [25, 50, 75])
    print(f"MonoShock-v0, {args.fidelity} fidelity, overrides {args.override or 'none'}"
          f"{f', working tree also {args.tree_override}' if args.tree_override else ''}: {args.rounds} rounds of "
          f"{args.steps} steps, one core each, CPU time")
    print(f"  {args.rev}: {np.median(old):.1f} us/step   working tree: {np.median(new):.1f} us/step")
    print(f"  {args.rev} / working tree per round: median {q2:.3f} [quartiles {q1:.3f}, {q3:.3f}]"
          f"   (> 1: the working tree is faster)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
