"""Acceptance of the oracle bound (issue 12): the oracle rows vs the tuned hybrid law on one split
of suite full (default: test; a report, never a choice: nothing here feeds back into a gain).

    python scripts/oracle_vs_hybrid.py [--split test] [--out DIR] [--workers 2]

Per scenario: a_w (Wk r.m.s.) and tyre-load r.m.s. of passive_nominal, hybrid, oracle (env's
10 ms valve) and oracle_ideal_valve (env with IDEAL_VALVE_OVERRIDES); ratios to passive nominal;
paired differences oracle - hybrid with bootstrap 95 % CIs (scipy.stats.bootstrap, BCa)."""
import argparse
import csv
import multiprocessing
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
import numpy as np
from scipy import stats

ROWS = ("passive_nominal", "hybrid", "oracle", "oracle_ideal_valve")
_ENVS = {}
_ROADS = {}


def _init(duration):
    from shockenv.envs import MonoShockEnv
    from shockenv.agents.oracle import IDEAL_VALVE_OVERRIDES
    _ENVS["default"] = MonoShockEnv(episode_duration_s=duration)
    _ENVS["ideal"] = MonoShockEnv(episode_duration_s=duration, overrides=list(IDEAL_VALVE_OVERRIDES))


def _job(args):
    name, sc = args
    from shockenv.agents.base import rollout
    from shockenv.agents.controllers import make_controller
    env = _ENVS["ideal" if name == "oracle_ideal_valve" else "default"]
    if sc.name not in _ROADS:
        cfg = env.config
        _ROADS[sc.name] = sc.road_profile(n_min_cycles_per_m=cfg.road.n_min_cycles_per_m,
                                          n_max_cycles_per_m=cfg.road.n_max_cycles_per_m)
    s = rollout(env, make_controller(name), seed=sc.seed, options=sc.with_profile(_ROADS[sc.name]).options,
                max_steps=sc.n_steps(env.config.control_rate_hz)).series
    return (float(np.sqrt(np.mean(s["wk_acc_sq_mean_m2ps4"]))), float(np.sqrt(np.mean(s["tyre_load_rel_sq_mean"]))),
            float(np.max(np.abs(s["travel_m"]))))


def ci(x):
    x = np.asarray(x)
    r = stats.bootstrap((x,), np.mean, confidence_level=0.95, n_resamples=5000, method="BCa",
                        random_state=np.random.default_rng(0))
    return float(np.mean(x)), float(r.confidence_interval.low), float(r.confidence_interval.high)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--split", default="test")
    ap.add_argument("--out", type=Path, default=Path("oracle_vs_hybrid_out"))
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--rows", nargs="+", default=list(ROWS), help="rows to run; the others from --reuse")
    ap.add_argument("--reuse", type=Path, default=None, help="a per_scenario CSV of an earlier run")
    a = ap.parse_args()
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from tune_baselines import split_scenarios
    scs = split_scenarios(a.split)
    dur = max(sc.duration_s for sc in scs)
    t0 = time.perf_counter()
    jobs = [(n, sc) for sc in sorted(scs, key=lambda s: -s.duration_s) for n in ROWS if n in a.rows]
    with ProcessPoolExecutor(a.workers, mp_context=multiprocessing.get_context("spawn"), initializer=_init,
                             initargs=(dur,)) as pool:
        res = dict(zip([(n, sc.name) for n, sc in jobs], pool.map(_job, jobs, chunksize=2)))
    if a.reuse is not None:
        with open(a.reuse) as f:
            for row in csv.DictReader(f):
                for n in ROWS:
                    if n not in a.rows:
                        res[(n, row["scenario"])] = tuple(float(row[f"{n}_{m}"]) for m in
                                                          ("wk_rms_mps2", "tyre_load_rms_rel", "travel_peak_m"))
    names = [sc.name for sc in scs]
    kinds = {sc.name: sc.kind for sc in scs}
    a.out.mkdir(parents=True, exist_ok=True)
    with open(a.out / f"per_scenario_{a.split}.csv", "w", newline="") as f:
        w = csv.writer(f)
        metrics = ("wk_rms_mps2", "tyre_load_rms_rel", "travel_peak_m")
        w.writerow(["scenario", "kind", *[f"{n}_{m}" for n in ROWS for m in metrics]])
        for s in names:
            w.writerow([s, kinds[s], *[v for n in ROWS for v in res[(n, s)]]])
    print(f"split {a.split}: {len(names)} scenarios, {time.perf_counter() - t0:.0f} s")
    for subset, sel in (("all", names), ("iso8608", [s for s in names if kinds[s] == "iso8608"]),
                        ("events", [s for s in names if kinds[s] != "iso8608"])):
        if not sel:
            continue
        base = np.array([res[("passive_nominal", s)] for s in sel])
        print(f"\n## {subset} ({len(sel)} scenarios): mean of per-scenario ratio to passive nominal - 1 [95% CI]")
        rel = {}
        for n in ROWS:
            r = np.array([res[(n, s)] for s in sel]) / base - 1.0
            rel[n] = r
            if n == "passive_nominal":
                continue  # the reference: 0 by construction
            m = [ci(r[:, k]) for k in range(3)]
            print(f"{n:20s} a_w {m[0][0]:+.1%} [{m[0][1]:+.1%}, {m[0][2]:+.1%}]  tyre {m[1][0]:+.1%} "
                  f"[{m[1][1]:+.1%}, {m[1][2]:+.1%}]  peak travel {m[2][0]:+.1%}")
        for n in ("oracle", "oracle_ideal_valve"):
            d = rel[n] - rel["hybrid"]
            dw, dt = ci(d[:, 0]), ci(d[:, 1])
            print(f"{n} - hybrid (points): a_w {dw[0]*100:+.2f} [{dw[1]*100:+.2f}, {dw[2]*100:+.2f}]  "
                  f"tyre {dt[0]*100:+.2f} [{dt[1]*100:+.2f}, {dt[2]*100:+.2f}]")


if __name__ == "__main__":
    main()
