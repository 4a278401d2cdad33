"""shockenv.fit input side: CSV records (columns, units, signs, checks), preprocessing (zero-phase
filter, whole cycles, trimmed motor start/stop, noise), the strict fit spec, and the measured
stroke of the rig (rest at the record's first position, same force as the sine it samples)."""

from __future__ import annotations

import csv
import warnings

import numpy as np
import pytest

from shockenv.config import ConfigError
from shockenv.damper import Damper
from shockenv.fit.io import RecordError, RecordFormat, ColumnMap, SignWarning, check_signs, read_record
from shockenv.fit.preprocess import prepare
from shockenv.fit.spec import load_spec
from shockenv.fit.synthetic import slider_crank
from shockenv.rig import MeasuredStroke, SineStroke, run_rig


def _write(path, header, rows):
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(header)
        w.writerows(rows)
    return path


def _record_rows(t, x_m, f_n):
    return list(zip(t, x_m, f_n))


@pytest.fixture()
def sine():
    """1 Hz, 20 mm slider-crank stroke at 1 kHz with a viscous-like force (rig convention)."""
    t = np.arange(0, 3.0, 1e-3)
    x = slider_crank(t, 1.0, 0.02, 6.0)
    v = np.gradient(x, t)
    f = -190.0 + 3000.0 * v
    return t, x, v, f


def test_units_signs_and_offset_are_converted(tmp_path, sine):
    t, x, v, f = sine
    path = _write(tmp_path / "r.csv", ["Time [ms]", "Pos [mm]", "Load [kN]"],
                  _record_rows(t * 1e3, -(x * 1e3 + 5.0), -f * 1e-3))  # compression-positive rig, zero at +5 mm
    fmt = RecordFormat(columns=ColumnMap(time="Time [ms]", displacement="Pos [mm]", force="Load [kN]"),
                       time_unit="ms", displacement_unit="mm", force_unit="kN", force_positive="compression",
                       displacement_positive="compression", displacement_zero=-5.0)
    rec = read_record(path, fmt)
    assert np.allclose(rec.t_s, t) and np.allclose(rec.x_m, x, atol=1e-12) and np.allclose(rec.force_n, f)


def test_wrong_sign_is_an_error_and_a_tension_offset_warns(sine):
    t, x, v, f = sine
    with pytest.raises(RecordError, match="correlate negatively.*force_positive"):
        check_signs("flipped", v, -f)
    with pytest.warns(SignWarning, match="tension"):
        check_signs("tared", v, f + 400.0)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert check_signs("ok", v, f) == pytest.approx(-190.0, abs=15.0)


def test_bad_files_name_the_column_and_line(tmp_path, sine):
    t, x, v, f = sine
    path = _write(tmp_path / "r.csv", ["time", "displacement", "force"], _record_rows(t, x, f))
    with pytest.raises(RecordError, match="columns.force = 'F'.*no such column"):
        read_record(path, RecordFormat(columns=ColumnMap(force="F")))
    rows = _record_rows(t, x, f)
    rows[10] = (t[10], "n/a", f[10])
    bad = _write(tmp_path / "bad.csv", ["time", "displacement", "force"], rows)
    with pytest.raises(RecordError, match="line 12, column 'displacement'"):
        read_record(bad)
    rows = _record_rows(t, x, f)
    rows[5] = (t[3], x[5], f[5])
    back = _write(tmp_path / "back.csv", ["time", "displacement", "force"], rows)
    with pytest.raises(RecordError, match="increase strictly"):
        read_record(back)
    with pytest.raises(ValueError, match="force_unit"):
        RecordFormat(force_unit="N/m")


def test_prepare_keeps_whole_steady_cycles_and_filters_without_lag(sine):
    t, x, v, f = sine
    fs, hold = 1000.0, 0.3
    n_hold = int(hold * fs)
    x_rec = np.concatenate([np.full(n_hold, x[0]), x, np.full(n_hold, x[-1])])  # motor start/stop
    f_rec = np.concatenate([np.full(n_hold, f[0]), f, np.full(n_hold, f[-1])])
    t_rec = np.arange(x_rec.size) / fs
    rng = np.random.default_rng(0)
    noisy_f = f_rec + 0.5 * rng.standard_normal(f_rec.size)
    from shockenv.fit.io import Record

    p = prepare(Record("r", t_rec, noisy_f, x_rec + 2e-6 * rng.standard_normal(x_rec.size)))
    # turning points next to a hold are found within about one filter time constant (1/cutoff)
    assert p.cycles == 3 and p.frequency_hz == pytest.approx(1.0, rel=0.03)
    assert p.t_s[-1] == pytest.approx(3.0, abs=0.05) and abs(p.t0_s - hold) < 0.05  # the holds are gone
    assert abs(p.x_m[0] - 0.02) < 1e-4  # starts at the extension turning point
    i0 = int(round(p.t0_s * fs))
    v_true = np.gradient(x_rec, t_rec)[i0:i0 + p.v_mps.size]
    inner = slice(100, -100)
    assert np.max(np.abs(p.v_mps[inner] - v_true[inner])) < 0.01 * np.max(np.abs(v_true))  # zero phase
    assert p.noise_n == pytest.approx(0.5, rel=0.2)


def test_measured_stroke_reproduces_the_sine_and_starts_at_rest_at_its_first_position():
    d = Damper(fidelity="reduced")
    sine = SineStroke(frequency_hz=2.0, amplitude_m=0.02, cycles=1.0, start="extension")
    t = np.arange(0.0, 0.5 + 1e-9, 1e-3)
    measured = MeasuredStroke(t, sine(t)[:, 0])
    a, b = run_rig(d, sine), run_rig(d, measured)
    n = min(a.t_s.size, b.t_s.size)
    assert np.max(np.abs(a.column("force_rig")[:n] - b.column("force_rig")[:n])) < 1.0
    # starting away from mid-stroke: the gas holds V_g0 + A_rod x0 at its adiabatic pressure
    shifted = MeasuredStroke(t, sine(t)[:, 0] - 0.03)
    y0 = shifted.rest_state(d)
    prm = d.params
    assert y0[-1] == pytest.approx(prm.gas.volume_m3 - prm.rod_area_m2 * 0.03)
    r = run_rig(d, shifted)
    assert r.column("x")[0] == pytest.approx(-0.03)
    assert r.column("p_g")[0] == pytest.approx(y0[0], rel=1e-9) and r.column("p_r")[0] == pytest.approx(y0[0])
    with pytest.raises(ValueError, match="outside the damper's stroke"):
        MeasuredStroke(t, sine(t)[:, 0] + 1.0).rest_state(d)


def test_spec_is_strict(tmp_path):
    good = ("records: [{file: a.csv}]\n"
            "parameters: [{key: rebound_valve.blow_off_pressure_pa, bounds: [1.0e5, 1.0e6]}]\n")
    (tmp_path / "good.yaml").write_text(good)
    spec = load_spec(tmp_path / "good.yaml")
    assert spec.path("a.csv") == tmp_path / "a.csv" and spec.parameters[0].transform == "log"
    for text, match in (
            (good + "solver: {startz: 2}\n", "startz"),
            (good.replace("[1.0e5, 1.0e6]", "[0.0, 1.0e6]"), "log transform needs low > 0"),
            (good.replace("[1.0e5, 1.0e6]", "[2.0e6, 1.0e6]"), "low < high"),
            (good + "format: {force_positive: up}\n", "force_positive"),
            (good + "fidelity: medium\n", "fidelity"),
    ):
        (tmp_path / "bad.yaml").write_text(text)
        with pytest.raises(ConfigError, match=match):
            load_spec(tmp_path / "bad.yaml")
    (tmp_path / "key.yaml").write_text(good.replace("blow_off_pressure_pa", "blow_off_pressure"))
    with pytest.raises(ConfigError, match="blow_off_pressure"):
        load_spec(tmp_path / "key.yaml").base_params()


def test_a_record_runs_at_its_oil_temperature():
    """``temperature_from_records``: the record's mean temperature sets fluid.temperature_c (Walther)."""
    from shockenv.config import apply_overrides
    from shockenv.damper import DamperParams
    from shockenv.fit.engine import counted_samples, simulate
    from shockenv.fit.io import Record
    from shockenv.fit.synthetic import synthetic_record

    d = DamperParams()
    s = synthetic_record(apply_overrides(d, {"fluid.temperature_c": 60.0}), frequency_hz=2.0, amplitude_m=0.03,
                         noise_n=0.0, x_noise_m=0.0)
    rec = Record("r", s.t_s, s.force_n, s.x_m, temperature_c=np.full(s.t_s.size, 60.0))
    warm, plain = prepare(rec, temperature="record"), prepare(rec)
    assert warm.temperature_c == 60.0 and plain.temperature_c is None
    i0 = int(round(warm.t0_s * 1000.0))
    truth = s.force_true_n[i0:i0 + warm.t_s.size]
    m = counted_samples(warm, 0.5)
    rms = [float(np.sqrt(np.mean((simulate(d, p, "reduced", 2e-4)[0] - truth)[m] ** 2))) for p in (warm, plain)]
    assert rms[0] < 0.1 < 1.0 < rms[1]  # at 60 degC the oil is thinner than the set's 0.013 Pa s
    with pytest.raises(RecordError, match="no temperature column"):
        prepare(Record("r", s.t_s, s.force_n, s.x_m), temperature="record")
