"""The road-holding reward weight whose trade-off matches the passive front where a controller sits.

    python scripts/front_weight.py BENCHMARK_DIR [--controllers mixed_sh_add skyhook_preview] [--window 3]

BENCHMARK_DIR is the output of ``shockenv benchmark`` (or ``shockenv evaluate``): its
``results.json`` holds the passive front of the reported split and each controller's mean point,
both in % of passive_nominal on the same road.

Why: the benchmark scores a controller by its a_w gain at equal tyre load against that front.
The training reward (``reward.normalise_by=passive``) is, per road,
``-(a^2 / a_0^2 + w T^2 / T_0^2)`` with a_0, T_0 the passive damper's values. Near a point
(a, T) (ratios to a_0, T_0) a move (da, dT) changes it by ``-2 (a da + w T dT)``, so the
reward's lines of equal value run along the front where ``w = -s a / T``, ``s = d a / d T`` the
front's slope there. With a smaller w the policy is paid for sliding along the front towards
softer settings, which the benchmark does not count; with a larger one, for sliding the other way.

The slope is the secant of the front over ``T +- window`` points of tyre load (the front is
piecewise linear between passive settings; one segment alone can be short). A point beyond the
front's end has no slope there (the gain is measured against the end point): it is reported as
such.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from shockenv.agents.benchmark import interpolate

BENCHMARK_FILE = "results.json"


def aligned_weights(results: dict, controllers: list[str] | None = None, window: float = 3.0) -> list[dict]:
    """Per controller of ``results`` (a benchmark's results.json, loaded): its mean point, the
    front's slope around it and the aligned road-holding weight (``None`` beyond the front)."""
    split = results["report_split"]
    front = results["passive_front"][split]
    fx, fy = np.asarray(front["front_aw_pct"], float), np.asarray(front["front_tyre_pct"], float)
    gains = results["front_gains"][split]
    rows = []
    for name in controllers or list(gains):
        if name not in gains:
            raise KeyError(f"controller {name!r}: not in {BENCHMARK_FILE} (has {sorted(gains)})")
        aw, tyre = gains[name]["aw_pct"]["mean"], gains[name]["tyre_pct"]["mean"]
        lo, hi = tyre - window, tyre + window
        inside = fy.min() <= tyre <= fy.max()
        slope = weight = None
        if inside:
            lo, hi = max(lo, fy.min()), min(hi, fy.max())
            a_lo, a_hi = (interpolate(fx, fy, at_y=t) for t in (lo, hi))
            slope = (a_hi - a_lo) / (hi - lo)
            weight = -slope * aw / tyre
        rows.append({"controller": name, "aw_pct": aw, "tyre_pct": tyre, "inside_front": inside,
                     "slope_aw_per_tyre": slope, "road_holding_weight": weight})
    return rows


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("benchmark_dir", type=Path)
    ap.add_argument("--controllers", nargs="+", default=None)
    ap.add_argument("--window", type=float, default=3.0, help="half-width of the secant, points of tyre load")
    args = ap.parse_args(argv)
    if not args.window > 0:
        ap.error(f"--window = {args.window!r}: must be > 0")
    results = json.loads((args.benchmark_dir / BENCHMARK_FILE).read_text())
    split = results["report_split"]
    tyre = results["passive_front"][split]["front_tyre_pct"]
    print(f"split {split}; front tyre load {min(tyre):.1f} .. {max(tyre):.1f} % of passive_nominal")
    print(f"{'controller':<20} {'a_w %':>7} {'tyre %':>7} {'slope':>8} {'weight':>7}")
    for r in aligned_weights(results, args.controllers, args.window):
        if r["inside_front"]:
            print(f"{r['controller']:<20} {r['aw_pct']:7.1f} {r['tyre_pct']:7.1f} {r['slope_aw_per_tyre']:8.2f} "
                  f"{r['road_holding_weight']:7.2f}")
        else:
            print(f"{r['controller']:<20} {r['aw_pct']:7.1f} {r['tyre_pct']:7.1f}  beyond the front's end")


if __name__ == "__main__":
    main()
