"""Write the benchmark suites ``configs/benchmark/full.yaml``, ``quick.yaml`` and ``heldout_cars.yaml``
(run from the repo root).

    python scripts/make_suites.py            # rewrite the files
    python scripts/make_suites.py --check    # exit 1 if a file differs from what this script writes

The suites are generated, not hand-written, so that every ISO 8608 road has its own seed and
no seed is shared between splits (``tests/integration/test_benchmark_splits.py`` checks the
written files). Seeds: ``SPLIT_BASE[split] + 100 * cell + k`` with ``cell`` the index of the
(class, speed) cell and ``k`` the realisation, so each split owns a disjoint seed range and every
scenario of the suite drives a road of its own (no two scenarios share a road shape).

* ``tuning`` (fit gains, train): ``N_TUNING`` roads per ISO cell, one event of each kind.
* ``validation`` (every choice: RL configs and seeds, law structure): ``N_VALIDATION`` per cell,
  events of other geometry and speed.
* ``test`` (reported; never used for a choice): ``N_TEST`` (>= 20) per cell, events drawn over a
  range of geometry and speed from a seeded generator, and the two swept sines (transmissibility).

``quick`` (the default of ``shockenv benchmark``) is a subset of ``full``'s ``test`` split: the
first ``N_QUICK`` roads of each cell, at the same seeds and duration, and three events, so its
numbers are a small-sample version of the full test numbers.

``heldout_cars`` drives cars and dampers other than the configured one (``Scenario.car``: factors
on it, ``shockenv.scenario.CarVariant``) on ISO roads: each split has its own cars (``tuning`` and
``validation`` cars near the edges of the training ranges :data:`TRAINING_RANGES`, which
``configs/env/monoshock_randomised.yaml`` draws from; ``test`` cars at or beyond them), and each
car its own roads, realisation ``j`` (the car's index) of a few cells of ``full``'s same split,
at the same seeds. ``heldout_roads`` is those roads with the configured car (a subset of ``full``,
scenario for scenario): a controller's gain on the held-out cars over its gain on the same roads
with the configured car is the share of its gain it keeps.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "configs" / "benchmark"

CLASSES = ("A", "B", "C", "D")
SPEEDS_MPS = (10.0, 20.0, 30.0)
ISO_DURATION_S = 8.0
SPLIT_BASE = {"tuning": 10_000, "validation": 20_000, "test": 30_000}
N_TUNING, N_VALIDATION, N_TEST, N_QUICK = 4, 6, 20, 2
EVENT_SEED = {"tuning": 1, "validation": 2, "test": 3}
N_EVENTS = {"tuning": 1, "validation": 2, "test": 6}  # per event kind


def _fmt(v: float) -> str:
    return f"{v:.4g}"


def iso_scenarios(split: str, n: int) -> list[dict]:
    out = []
    for cell, (c, v) in enumerate((c, v) for c in CLASSES for v in SPEEDS_MPS):
        for k in range(n):
            seed = SPLIT_BASE[split] + 100 * cell + k
            out.append({"name": f"iso_{c}_{v:g}mps_r{seed}", "split": split, "kind": "iso8608", "road_class": c,
                        "speed_mps": v, "road_seed": seed, "duration_s": ISO_DURATION_S})
    return out


def _lead(speed: float) -> float:
    return round(max(1.0 * speed, 4.0), 1)  # 1 s of level road (at least 4 m) before the event


def event_scenarios(split: str, n: int) -> list[dict]:
    """``n`` humps, potholes, steps with geometry and speed drawn from a seeded generator."""
    rng = np.random.default_rng(EVENT_SEED[split])
    out = []
    for i in range(n):
        kmh = float(rng.uniform(15.0, 45.0))
        h, length = float(rng.uniform(0.05, 0.10)), float(rng.uniform(3.0, 4.5))
        shape = ("circular", "cosine")[int(rng.integers(2))]
        v = round(kmh / 3.6, 3)
        out.append({"name": f"{split}_hump_{i}", "split": split, "kind": "speed_hump",
                    "description": f"{shape} speed hump {h * 1e3:.0f} mm x {length:.1f} m at {kmh:.0f} km/h",
                    "speed_mps": v, "lead_in_m": _lead(v), "height_m": round(h, 4), "length_m": round(length, 2),
                    "shape": shape, "duration_s": round(1.0 + length / v + 4.0, 2)})
    for i in range(n):
        kmh = float(rng.uniform(25.0, 80.0))
        depth, length = float(rng.uniform(0.03, 0.08)), float(rng.uniform(0.4, 1.2))
        edge_len = float(rng.uniform(0.05, 0.2))
        v = round(kmh / 3.6, 3)
        out.append({"name": f"{split}_pothole_{i}", "split": split, "kind": "pothole",
                    "description": f"pothole {depth * 1e3:.0f} mm deep, {length:.2f} m long, {edge_len:.2f} m "
                                   f"smooth walls, at {kmh:.0f} km/h",
                    "speed_mps": v, "lead_in_m": _lead(v), "depth_m": round(depth, 4), "length_m": round(length, 3),
                    "edge": "smooth", "edge_length_m": round(edge_len, 3), "duration_s": 3.0})
    for i in range(n):
        kmh = float(rng.uniform(20.0, 60.0))
        h = float(rng.uniform(0.02, 0.06)) * (1 if i % 2 == 0 else -1)
        ramp = float(rng.uniform(0.1, 0.3))
        v = round(kmh / 3.6, 3)
        out.append({"name": f"{split}_step_{i}", "split": split, "kind": "step",
                    "description": f"step {'up' if h > 0 else 'down'} {abs(h) * 1e3:.0f} mm over a {ramp:.2f} m "
                                   f"smooth ramp at {kmh:.0f} km/h",
                    "speed_mps": v, "lead_in_m": _lead(v), "height_m": round(h, 4), "ramp_length_m": round(ramp, 3),
                    "edge": "smooth", "duration_s": 4.0})
    return out


#: the randomisation ranges a robust policy trains with (configs/env/monoshock_randomised.yaml):
#: factors on the configured car, air an absolute fraction
TRAINING_RANGES = {"sprung_mass": (0.8, 1.2), "tyre_stiffness": (0.9, 1.1), "gas_charge": (0.75, 1.0),
                   "valve_wear": (0.85, 1.1), "entrained_air_fraction": (0.0, 0.02)}
#: per split: the held-out cars (name -> CarVariant fields) and the ISO cells (class, speed) each drives
HELDOUT_CARS = {
    "tuning": {"heavy": {"sprung_mass": 1.2}, "light": {"sprung_mass": 0.8}, "worn": {"valve_wear": 0.85},
               "low_gas": {"gas_charge": 0.75}},
    "validation": {"heavy": {"sprung_mass": 1.25}, "worn": {"valve_wear": 0.8}, "low_gas": {"gas_charge": 0.6},
                   "mixed": {"sprung_mass": 0.8, "tyre_stiffness": 1.15, "entrained_air_fraction": 0.03}},
    "test": {"laden": {"sprung_mass": 1.3}, "light": {"sprung_mass": 0.7}, "worn": {"valve_wear": 0.75},
             "low_gas": {"gas_charge": 0.5}, "aerated": {"entrained_air_fraction": 0.05},
             "old": {"sprung_mass": 1.2, "tyre_stiffness": 0.85, "gas_charge": 0.7, "valve_wear": 0.8,
                     "entrained_air_fraction": 0.03}},
}
HELDOUT_CELLS = {"tuning": (("C", 20.0), ("D", 20.0)), "validation": (("C", 20.0), ("D", 20.0)),
                 "test": (("B", 20.0), ("C", 20.0), ("C", 30.0), ("D", 10.0))}


def heldout_scenarios() -> list[dict]:
    """Each split's cars on their own roads: realisation ``j`` (the car's index) of each cell,
    the seed ``full`` gives that road in the same split."""
    from shockenv.scenario import CarVariant

    cells = [(c, v) for c in CLASSES for v in SPEEDS_MPS]
    limit = {"tuning": N_TUNING, "validation": N_VALIDATION, "test": N_TEST}
    out = []
    for split, cars in HELDOUT_CARS.items():
        assert len(cars) <= limit[split], split  # realisations full has in this split
        for j, (car, factors) in enumerate(cars.items()):
            variant = CarVariant(**factors)
            for c, v in HELDOUT_CELLS[split]:
                seed = SPLIT_BASE[split] + 100 * cells.index((c, v)) + j
                out.append({"name": f"{split}_{car}_{c}_{v:g}mps_r{seed}", "split": split, "kind": "iso8608",
                            "description": f"ISO 8608 class {c}, {v:g} m/s, road seed {seed}; car: "
                                           f"{variant.describe()}",
                            "road_class": c, "speed_mps": v, "road_seed": seed, "duration_s": ISO_DURATION_S,
                            "car": variant.to_mapping()})
    return out


def heldout_roads(heldout: list[dict]) -> list[dict]:
    """The held-out cars' roads with the configured car: ``full``'s scenarios at those seeds."""
    out = []
    for sc in heldout:
        c, v, seed = sc["road_class"], sc["speed_mps"], sc["road_seed"]
        out.append({"name": f"iso_{c}_{v:g}mps_r{seed}", "split": sc["split"], "kind": "iso8608", "road_class": c,
                    "speed_mps": v, "road_seed": seed, "duration_s": ISO_DURATION_S})
    return out


SWEEPS = [
    {"name": "test_sweep_disp_5mm", "split": "test", "kind": "swept_sine",
     "description": "log sweep 0.5-20 Hz in 60 s, 5 mm constant displacement, at 20 m/s",
     "speed_mps": 20.0, "lead_in_m": 40.0, "amplitude_m": 0.005, "f_start_hz": 0.5, "f_end_hz": 20.0,
     "sweep_duration_s": 60.0, "sweep": "log", "amplitude_mode": "displacement", "duration_s": 64.0},
]


def _yaml(name: str, description: str, header: str, scenarios: list[dict]) -> str:
    import yaml

    lines = [f"# {line}".rstrip() for line in header.strip().splitlines()]
    lines += ["# GENERATED by scripts/make_suites.py: edit the script, not this file.", f"name: {name}",
              f"description: {description}", "scenarios:"]
    for sc in scenarios:
        body = yaml.safe_dump(sc, default_flow_style=True, sort_keys=False, width=10_000).strip()
        lines.append(f"  - {body}")
    return "\n".join(lines) + "\n"


def suites() -> dict[str, str]:
    full = []
    for split, n_iso in (("tuning", N_TUNING), ("validation", N_VALIDATION), ("test", N_TEST)):
        full += iso_scenarios(split, n_iso) + event_scenarios(split, N_EVENTS[split])
    full += SWEEPS
    test_iso = iso_scenarios("test", N_TEST)
    quick = [s for s in test_iso if (s["road_seed"] % 100) < N_QUICK]
    test_events = event_scenarios("test", N_EVENTS["test"])
    quick += [next(s for s in test_events if s["kind"] == k) for k in ("speed_hump", "pothole", "step")]
    counts = {sp: sum(s["split"] == sp for s in full) for sp in SPLIT_BASE}
    head_full = (f"Controller benchmark, full suite ({len(full)} scenarios: "
                 + ", ".join(f"{k} {v}" for k, v in counts.items()) + ").\n"
                 f"ISO 8608 classes {'-'.join(CLASSES[::3])} at {', '.join(f'{v:g}' for v in SPEEDS_MPS)} m/s, "
                 f"{ISO_DURATION_S:g} s each; every road has its own seed\n"
                 f"(tuning {N_TUNING}, validation {N_VALIDATION}, test {N_TEST} per class/speed cell; seed ranges "
                 + ", ".join(f"{k} {v}.." for k, v in SPLIT_BASE.items()) + ");\n"
                 "humps, potholes and steps of varied geometry and speed per split; a swept sine in test.\n"
                 "tuning: fit gains, train. validation: every choice. test: report only.")
    head_quick = (f"Controller benchmark, quick suite (the default of `shockenv benchmark`, {len(quick)} scenarios):\n"
                  f"the first {N_QUICK} roads of each ISO cell of full's test split and three of its events.\n"
                  "A small-sample view of the test split: use --suite full for the paper-grade numbers.")
    heldout = heldout_scenarios()
    n_held = {sp: sum(s["split"] == sp for s in heldout) for sp in SPLIT_BASE}
    ranges = ", ".join(f"{k} {lo:g}..{hi:g}" for k, (lo, hi) in TRAINING_RANGES.items())
    head_held = (f"Controller benchmark, held-out cars and dampers ({len(heldout)} scenarios: "
                 + ", ".join(f"{k} {v}" for k, v in n_held.items()) + ").\n"
                 "Each scenario pins its car (car: factors on the env's configured car and damper, air absolute);\n"
                 "the passive front is computed on each scenario's own car. Each split has its own cars, each car\n"
                 f"its own roads (realisation j of full's same-split cells, same seeds). Training ranges: {ranges}\n"
                 "(configs/env/monoshock_randomised.yaml); test cars lie at or beyond their edges.")
    return {"full": _yaml("full", "ISO 8608 A-D at 10/20/30 m/s, independent roads per split, varied events",
                          head_full, full),
            "quick": _yaml("quick", "the default suite, a small subset of the test split of full", head_quick, quick),
            "heldout_cars": _yaml("heldout_cars", "cars and dampers outside the training ranges, on ISO roads of full",
                                  head_held, heldout),
            "heldout_roads": _yaml("heldout_roads", "the roads of heldout_cars with the configured car (a subset of full)",
                                   "Controller benchmark: the roads of heldout_cars, scenario for scenario, with the "
                                   "configured car\n(the same scenarios as in full). A controller's front-relative "
                                   "gain on heldout_cars over its gain here\nis the share it keeps on held-out cars.",
                                   heldout_roads(heldout))}


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--check", action="store_true", help="compare instead of writing")
    args = p.parse_args(argv)
    stale = []
    for name, text in suites().items():
        path = OUT / f"{name}.yaml"
        if args.check:
            if not path.is_file() or path.read_text(encoding="utf-8") != text:
                stale.append(path)
        else:
            path.write_text(text, encoding="utf-8")
            print(f"wrote {path}")
    for path in stale:
        print(f"{path} differs from what scripts/make_suites.py writes", file=sys.stderr)
    return 1 if stale else 0


if __name__ == "__main__":
    sys.exit(main())
