"""`shockenv fit` acceptance: a synthetic round trip (issue 14).

The shipped example's records were simulated from known parameters
(``shockenv.fit.synthetic.EXAMPLE_TRUTH``: per-direction blow-off pressure, bleed area and open
disc compliance) with 0.5 N load-cell noise, 2 um displacement noise, a tare per record, a
slider-crank's second harmonic, motor holds, and one file in the opposite force convention.
The fit must recover the force within the noise and every identifiable parameter within its
reported 95 % interval, from two different starting points. Reduced fidelity, two short records,
six parameters: ~15 s on one core.
"""

from __future__ import annotations

import csv
import json
import warnings

import numpy as np
import pytest

from shockenv.cli import main
from shockenv.config import load_config
from shockenv.damper import DamperParams
from shockenv.fit.synthetic import EXAMPLE_RECORDS, EXAMPLE_TRUTH

NOISE_N = 0.5


@pytest.fixture(scope="module")
def example_out(tmp_path_factory):
    out = tmp_path_factory.mktemp("fit") / "example"
    assert main(["fit", "--example", "--out", str(out), "--quiet"]) == 0
    return out


def _rows(path):
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


def test_round_trip_recovers_the_force_within_the_noise(example_out):
    records = {r["name"]: r for r in _rows(example_out / "records.csv")}
    tares = {name.removesuffix(".csv"): tare for name, _, _, _, tare, _ in EXAMPLE_RECORDS}
    assert set(records) == set(tares)
    for name, r in records.items():
        assert float(r["rms_after_n"]) < 1.1 * NOISE_N, r  # the residual is the noise
        assert float(r["nrmse_after"]) < 0.2 * float(r["nrmse_before"])
        assert float(r["tare_n"]) == pytest.approx(tares[name], abs=0.3)


def test_round_trip_recovers_each_parameter_within_its_interval_from_two_starts(example_out):
    params = _rows(example_out / "parameters.csv")
    assert {p["key"] for p in params} == set(EXAMPLE_TRUTH)
    fit = json.loads((example_out / "fit.json").read_text())
    starts = fit["starts"]
    assert len(starts) >= 2
    initial = np.array([s["initial"] for s in starts])
    assert np.max(np.abs(np.log(initial[1] / initial[0]))) > 0.2  # really different starting points
    for j, p in enumerate(params):
        assert p["identifiable"] == "True", p
        lo, hi = float(p["ci95_low"]), float(p["ci95_high"])
        truth = EXAMPLE_TRUTH[p["key"]]
        assert lo <= truth <= hi, p
        assert hi / lo < 1.05  # informative: within a few per cent
        for s in starts:  # every start converged to the same answer
            assert lo <= s["final"][j] <= hi, (p["key"], s)


def test_fitted_set_carries_its_provenance_and_loads(example_out):
    params = load_config(DamperParams, example_out / "example_fitted.yaml")
    assert params.name == "example_fitted"
    assert "slow_1hz.csv" in params.source and "fast_2hz.csv" in params.source and "NRMSE" in params.source
    assert params.rebound_valve.blow_off_pressure_pa == pytest.approx(EXAMPLE_TRUTH["rebound_valve.blow_off_pressure_pa"],
                                                                     rel=0.01)
    for name in ("summary.md", "correlation.csv", "plots/slow_1hz_force_velocity.png",
                 "plots/fast_2hz_force_displacement.png"):
        assert (example_out / name).is_file(), name


def test_unidentifiable_and_bound_parameters_are_flagged():
    """A parameter with no effect (the air's polytropic index when there is no entrained air) is
    unidentifiable; a blow-off pressure whose bounds exclude the truth ends on a bound."""
    from shockenv.config import apply_overrides
    from shockenv.fit.engine import fit
    from shockenv.fit.io import Record
    from shockenv.fit.preprocess import prepare
    from shockenv.fit.spec import FitSpec, ParameterSpec, RecordSpec, SolverSpec
    from shockenv.fit.synthetic import synthetic_record

    truth = apply_overrides(DamperParams(), EXAMPLE_TRUTH)
    s = synthetic_record(truth, frequency_hz=2.0, amplitude_m=0.03, cycles=2, seed=5)
    rec = prepare(Record("r", s.t_s, s.force_n, s.x_m))
    spec = FitSpec(records=(RecordSpec("r"),),
                   parameters=(ParameterSpec("rebound_valve.blow_off_pressure_pa", (1.0e5, 2.5e5)),
                               ParameterSpec("fluid.air_polytropic_index", (1.0, 1.67), transform="linear")),
                   fixed=tuple(f"{k}={v}" for k, v in EXAMPLE_TRUTH.items() if "rebound_valve.blow_off" not in k),
                   solver=SolverSpec(starts=1, workers=1, max_nfev=8))
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        result = fit(spec, [rec], progress=False)
    pbo, air = result.estimates
    assert pbo.on_bound and pbo.value == pytest.approx(2.5e5, rel=1e-3)
    assert not air.identifiable and "does not change the force" in air.note
    text = " ".join(str(w.message) for w in caught)
    assert "ends on a bound" in text and "fluid.air_polytropic_index is not identifiable" in text


def test_fit_usage_errors_are_one_line(tmp_path, capsys):
    out = str(tmp_path / "out")
    assert main(["fit", "--out", out]) == 2
    assert "give a SPEC.yaml or --example" in capsys.readouterr().err
    assert main(["fit", str(tmp_path / "none.yaml"), "--out", out]) == 2
    assert "no such file" in capsys.readouterr().err
    spec = tmp_path / "spec.yaml"
    spec.write_text("records: [{file: missing.csv}]\n"
                    "parameters: [{key: rebound_valve.blow_off_pressure_pa, bounds: [1.0e5, 1.0e6]}]\n")
    assert main(["fit", str(spec), "--out", out]) == 2
    assert "missing.csv" in capsys.readouterr().err
    spec.write_text("records: [{file: a.csv}]\nparameters: []\nsolvr: {}\n")
    assert main(["fit", str(spec), "--out", out]) == 2
    assert "solvr" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


def test_dyno_takes_a_measured_motion(tmp_path, capsys):
    t = np.arange(0.0, 1.0, 1e-3)
    x_mm = 20.0 * np.cos(2 * np.pi * 2.0 * t)
    motion = tmp_path / "motion.csv"
    with open(motion, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["t", "pos"])
        w.writerows(zip(t, x_mm))
    fmt = tmp_path / "fmt.yaml"
    fmt.write_text("columns: {time: t, displacement: pos}\ndisplacement_unit: mm\n")
    out_csv, out_png = tmp_path / "d.csv", tmp_path / "d.png"
    assert main(["dyno", "--motion", str(motion), "--motion-format", str(fmt), "--fidelity", "reduced",
                 "--csv", str(out_csv), "--plot", str(out_png), "--quiet"]) == 0
    rows = _rows(out_csv)
    x = np.array([float(r["x [m]"]) for r in rows])
    assert x[0] == pytest.approx(0.02, abs=1e-4) and x.min() == pytest.approx(-0.02, abs=5e-4)
    force = np.array([float(r["force_rig [N]"]) for r in rows])
    assert np.all(np.isfinite(force)) and force.max() > 100 and force.min() < -300
    assert main(["dyno", "--motion", str(motion), "--freq", "2", "--csv", str(out_csv)]) == 2
    assert "not allowed with --freq" in capsys.readouterr().err
    assert main(["dyno", "--motion", str(motion), "--csv", str(out_csv)]) == 2
    assert "columns.time = 'time'" in capsys.readouterr().err
