"""Tune the baseline controllers' gains on the tuning roads only, and write configs/agents/.

Each controller's gains are chosen by a grid search that minimises its design objective,
averaged over the tuning scenarios (ISO 8608 classes A-D at 10, 20 and 30 m/s, road seed 1;
the held-out benchmark scenarios use other seeds and events):

* comfort laws (skyhook, skyhook on-off, ADD, Mixed SH-ADD): Wk-weighted r.m.s. body
  acceleration relative to passive nominal, with the r.m.s. dynamic tyre load allowed to grow
  by at most 5 % (beyond it a steep penalty): a comfort law that gave up road holding would
  simply be the soft passive setting;
* groundhook: r.m.s. dynamic tyre load relative to passive nominal;
* hybrid: the mean of both relative values.

    python scripts/tune_baselines.py            # full grid (~3 min), writes configs/agents/*.yaml
    python scripts/tune_baselines.py --dry-run  # print the table only
"""

from __future__ import annotations

import argparse
import itertools
import time
from dataclasses import fields
from pathlib import Path

import numpy as np

from shockenv.agents.base import rollout
from shockenv.agents.controllers import CONTROLLERS, Passive
from shockenv.envs import MonoShockEnv

ROOT = Path(__file__).resolve().parents[1]
TUNING = [{"road_class": c, "speed_mps": v, "road_seed": 1} for c in "ABCD" for v in (10.0, 20.0, 30.0)]

GRIDS = {
    "skyhook": {"c_sky_nspm": [1500.0, 2500.0, 4000.0], "min_firmness": [0.0, 0.2, 0.35]},
    "skyhook_on_off": {"max_firmness": [0.6, 1.0], "min_firmness": [0.0, 0.2, 0.35]},
    "groundhook": {"c_gnd_nspm": [500.0, 800.0, 1200.0, 1800.0], "min_firmness": [0.35, 0.45, 0.55]},
    "hybrid": {"c_nspm": [1500.0, 2500.0], "alpha": [0.5, 0.7, 0.9], "min_firmness": [0.0, 0.3]},
    "add": {"max_firmness": [0.6, 1.0], "min_firmness": [0.0, 0.2, 0.35]},
    "mixed_sh_add": {"alpha_s": [0.05, 0.1, 0.2], "max_firmness": [0.6, 1.0], "min_firmness": [0.0, 0.2, 0.35]},
}
OBJECTIVE = {"groundhook": "tyre", "hybrid": "both"}
TYRE_ALLOWANCE = 0.05  # comfort laws: tyre load may grow this much relative to passive nominal


def scores(env, controller, scenarios) -> tuple[np.ndarray, np.ndarray]:
    """Wk r.m.s. [m/s^2] and r.m.s. dynamic tyre load [1] on each scenario."""
    wk, tyre = [], []
    for opts in scenarios:
        s = rollout(env, controller, seed=0, options=opts).series
        wk.append(np.sqrt(np.mean(s["wk_acc_sq_mean_m2ps4"])))
        tyre.append(np.sqrt(np.mean(s["tyre_load_rel_sq_mean"])))
    return np.array(wk), np.array(tyre)


def run(names: list[str] | None = None, scenarios: list[dict] | None = None, quiet: bool = False) -> dict:
    scenarios = TUNING if scenarios is None else scenarios
    env = MonoShockEnv()
    base_wk, base_tyre = scores(env, Passive(), scenarios)
    best = {}
    for name in names or list(GRIDS):
        grid = GRIDS[name]
        keys = list(grid)
        results = []
        for values in itertools.product(*(grid[k] for k in keys)):
            gains = dict(zip(keys, values))
            wk, tyre = scores(env, CONTROLLERS[name](**gains), scenarios)
            rel_wk, rel_tyre = float(np.mean(wk / base_wk - 1)), float(np.mean(tyre / base_tyre - 1))
            comfort = rel_wk + 10.0 * max(rel_tyre - TYRE_ALLOWANCE, 0.0)
            obj = {"tyre": rel_tyre, "both": 0.5 * (rel_wk + rel_tyre)}.get(OBJECTIVE.get(name, "comfort"), comfort)
            results.append((obj, gains, rel_wk, rel_tyre))
            if not quiet:
                print(f"{name:15s} {gains}  Wk {rel_wk:+.1%}  tyre {rel_tyre:+.1%}", flush=True)
        obj, gains, rel_wk, rel_tyre = min(results, key=lambda r: r[0])
        best[name] = {"gains": gains, "objective": OBJECTIVE.get(name, "comfort"), "rel_wk": rel_wk,
                      "rel_tyre": rel_tyre, "grid": grid}
    return best


def write_configs(best: dict, folder: Path = ROOT / "configs" / "agents") -> None:
    folder.mkdir(parents=True, exist_ok=True)
    for name, b in best.items():
        valid = {f.name for f in fields(CONTROLLERS[name])}
        lines = [f"# {name}: gains tuned by scripts/tune_baselines.py on the tuning split only",
                 "# (ISO 8608 A-D at 10, 20, 30 m/s, road seed 1; default vehicle and damper).",
                 f"# Objective: {b['objective']} relative to passive nominal"
                 + (f" (tyre load within +{TYRE_ALLOWANCE:.0%})" if b["objective"] == "comfort" else "")
                 + f"; grid: {b['grid']}.",
                 f"# Tuning result: Wk r.m.s. {b['rel_wk']:+.1%}, tyre-load r.m.s. {b['rel_tyre']:+.1%}.",
                 f"name: {name}"]
        lines += [f"{k}: {v}" for k, v in b["gains"].items() if k in valid]
        (folder / f"{name}.yaml").write_text("\n".join(lines) + "\n")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--controllers", nargs="+", choices=sorted(GRIDS), default=None)
    ap.add_argument("--dry-run", action="store_true", help="do not write configs/agents/")
    ap.add_argument("--quiet", action="store_true")
    args = ap.parse_args(argv)
    t0 = time.perf_counter()
    best = run(args.controllers, quiet=args.quiet)
    for name, b in best.items():
        print(f"best {name:15s} {b['gains']}  Wk {b['rel_wk']:+.1%}  tyre {b['rel_tyre']:+.1%}")
    if not args.dry_run:
        write_configs(best)
        print(f"wrote configs/agents/*.yaml in {time.perf_counter() - t0:.0f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
