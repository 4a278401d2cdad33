"""The controller benchmark (agents/benchmark/, configs/benchmark/, ``shockenv benchmark``).

Runs use the CI suite (seven short scenarios) with the reduced damper, two controllers and a
small passive front (3-point sweep, 2 x 2 grid); the whole file takes some seconds, most of it
starting worker processes.
"""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import numpy as np
import pytest

from shockenv.agents.base import Episode
from shockenv.agents.benchmark import (
    DEFAULT_CONTROLLERS,
    FrontSpec,
    METRIC_KEYS,
    METRICS,
    REFERENCE,
    episode_metrics,
    load_suite,
    make_controller,
    relative_pct,
    resolve_controllers,
    run_benchmark,
    transmissibility,
    write_results,
)
from shockenv.cli import main
from shockenv.config import ConfigError
from shockenv.metrics import RideMetrics
from shockenv.scenario import Scenario

CONTROLLERS = [REFERENCE, "skyhook_on_off"]
ENV = {"fidelity": "reduced"}
STATIC_N = 1000.0


SMALL_FRONT = FrontSpec(firmness_points=3, grid_points=2)


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """The CI suite run in this process and over two worker processes (the second without the cache)."""
    cache = tmp_path_factory.mktemp("front_cache")
    kw = dict(env_kwargs=ENV, progress=False, front=SMALL_FRONT, cache_dir=cache, n_resamples=300)
    one = run_benchmark(CONTROLLERS, "ci", workers=1, **kw)
    two = run_benchmark(CONTROLLERS, "ci", workers=2, use_cache=False, **kw)
    return one, two


def _write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "suite.yaml"
    path.write_text(text)
    return path


ISO = "{name: r, split: tuning, kind: iso8608, road_class: C, speed_mps: 20.0, road_seed: 1, duration_s: 2.0"


# --------------------------------------------------------------------------- suite files
def test_shipped_suites_load_and_cover_the_brief() -> None:
    """Splits and seeds are tested in test_benchmark_splits.py; here: the ci suite stays small and has
    what the plots need, and the default is quick."""
    from shockenv.agents.benchmark import DEFAULT_SUITE

    ci = load_suite("ci")
    assert len(ci.scenarios) <= 8 and ci.max_duration_s <= 10.0 and ci.splits == ("tuning", "validation", "test")
    assert {s.kind for s in ci.scenarios} >= {"iso8608", "speed_hump", "swept_sine"}
    assert DEFAULT_SUITE == "quick"
    hump = next(s for s in load_suite("full").scenarios if s.kind == "speed_hump" and s.split == "test")
    assert hump.event_start_s >= 1.0


def test_unknown_key_raises(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match=r"scenarios\[0\]\.colour"):
        load_suite(_write(tmp_path, f"name: t\nscenarios:\n  - {ISO}, colour: red}}\n"))
    with pytest.raises(ConfigError, match="unknown key.*extra"):
        load_suite(_write(tmp_path, f"name: t\nextra: 1\nscenarios:\n  - {ISO}}}\n"))


@pytest.mark.parametrize("scenario, message", [
    ("{name: p, split: tuning, kind: pothole, speed_mps: 10.0, depth_m: 0.05, length_m: 0.5, amplitude_m: 0.1}",
     "does not apply"),
    ("{name: r, split: tuning, kind: iso8608, road_class: C, speed_mps: 20.0}", "road_seed.*required"),
    ("{name: h, split: tuning, kind: speed_hump, speed_mps: 1.0, duration_s: 2.0}", "too short"),
    ("{name: r, split: train, kind: iso8608, road_class: C, speed_mps: 20.0, road_seed: 1}", "split"),
    ("{name: r, split: tuning, kind: iso8608, road_class: C, speed_mps: 20, road_seed: 1.5}", "road_seed"),
])
def test_invalid_scenarios_raise(tmp_path: Path, scenario: str, message: str) -> None:
    with pytest.raises(ConfigError, match=message):
        load_suite(_write(tmp_path, f"name: t\nscenarios:\n  - {scenario}\n"))


def test_duplicate_names_and_missing_suite_raise(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match="duplicate"):
        load_suite(_write(tmp_path, f"name: t\nscenarios:\n  - {ISO}}}\n  - {ISO}}}\n"))
    with pytest.raises(ConfigError, match="no benchmark suite"):
        load_suite("no_such_suite")


def test_scenarios_are_reproducible() -> None:
    a, b = load_suite("full"), load_suite("full")
    assert a == b
    for sc in a.scenarios:
        p, q = sc.road_profile(), b[sc.name].road_profile()
        np.testing.assert_array_equal(p.x_m, q.x_m)
        np.testing.assert_array_equal(p.z_m, q.z_m)
    s1, s2 = a["iso_C_20mps_r30700"].road_profile(), a["iso_C_20mps_r30701"].road_profile()
    assert not np.allclose(s1.z_m, s2.z_m)
    hump = a["test_hump_0"]
    lead = hump.road_profile().height(np.linspace(0.0, hump.lead_in, 50))
    assert np.all(lead == 0.0)  # flat lead-in: the car starts at rest


# --------------------------------------------------------------------------- metrics
def _synthetic_episode() -> Episode:
    n = 4
    series = {
        "wk_acc_sq_mean_m2ps4": np.full(n, 4.0),
        "wk_acc_4th_mean_m4ps8": np.full(n, 16.0),
        "wk_acc_peak_mps2": np.array([1.0, 3.0, 2.0, 2.0]),
        "acc_sq_mean_m2ps4": np.full(n, 9.0),
        "acc_sprung_mps2": np.array([1.0, -4.0, 2.0, 0.5]),
        "tyre_load_rel_sq_mean": np.full(n, 0.01),
        "tyre_force_n": STATIC_N * np.array([1.0, 1.2, 0.5, 1.0]),
        "lift_off": np.array([False, False, True, False]),
        "travel_m": np.array([0.01, -0.01, 0.01, -0.01]),
        "bump_stop": np.array([True, False, True, True]),
        "damper_work_j": np.array([1.0, 2.0, 3.0, 4.0]),
        "peak_pressure_pa": np.array([1e6, 3e6, 2e6, 1e6]),
        "cavitation": np.array([False, True, False, False]),
    }
    valves = np.array([[0.0, 0.0], [0.5, 0.1], [0.5, 0.1], [0.0, 0.1]])
    return Episode("c", "s", 0.005, series, np.zeros(n), np.zeros((n, 2)), valves)


def test_metrics_match_hand_computation() -> None:
    m = episode_metrics(_synthetic_episode(), STATIC_N)
    assert list(m) == list(METRIC_KEYS)
    # one metric set: the benchmark's keys are RideMetrics' fields (all but the record length)
    assert list(METRIC_KEYS) == [f for f in RideMetrics.__dataclass_fields__ if f != "duration_s"]
    assert m["wk_rms_mps2"] == pytest.approx(2.0)
    assert m["vdv_mps175"] == pytest.approx((4 * 16.0 * 0.005) ** 0.25)
    assert m["wk_crest_factor_ratio"] == pytest.approx(1.5)
    assert m["acc_rms_mps2"] == pytest.approx(3.0)
    assert m["acc_peak_mps2"] == pytest.approx(4.0)
    assert m["tyre_load_rms_rel"] == pytest.approx(0.1)
    assert m["tyre_load_peak_rel"] == pytest.approx(0.5)
    assert m["lift_off_time_frac"] == pytest.approx(0.25)
    assert m["travel_rms_m"] == pytest.approx(0.01)
    assert m["travel_peak_m"] == pytest.approx(0.01)
    assert m["bump_stop_contacts_count"] == 2
    assert m["damper_energy_j"] == pytest.approx(10.0)
    assert m["damper_power_mean_w"] == pytest.approx(10.0 / 0.02)
    assert m["pressure_peak_pa"] == pytest.approx(3e6)
    assert m["cavitation_time_frac"] == pytest.approx(0.25)
    # entry 0 moves 0.5 + 0 + 0.5, entry 1 moves 0.1 + 0 + 0 over 3 intervals of 5 ms
    assert m["valve_activity_per_s"] == pytest.approx(0.5 * (1.0 / 3 + 0.1 / 3) / 0.005)


def test_relative_pct() -> None:
    assert relative_pct(1.1, 1.0) == pytest.approx(10.0)
    assert relative_pct(0.5, 2.0) == pytest.approx(-75.0)
    assert relative_pct(0.0, 0.0) == 0.0
    assert math.isnan(relative_pct(1.0, 0.0))


def test_transmissibility_of_a_gain_and_delay() -> None:
    fs = 200.0
    t = np.arange(int(40 * fs)) / fs
    x = np.sin(2 * np.pi * 0.5 * 40 / np.log(40) * (np.exp(np.log(40) * t / 40) - 1))  # 0.5-20 Hz log sweep
    y = 3.0 * np.roll(x, 2)
    h = transmissibility(x, y, fs, 1.0, 15.0)
    np.testing.assert_allclose(h["gain"], 3.0, rtol=0.03)
    assert np.all(h["coherence"] > 0.95)


# --------------------------------------------------------------------------- controllers
def test_controller_gain_files_are_strict(tmp_path: Path) -> None:
    (tmp_path / "skyhook.yaml").write_text("name: skyhook\nc_sky_nspm: 1234.0\nmin_firmness: 0.1\n")
    c = make_controller("skyhook", agents_dir=tmp_path)
    assert (c.c_sky_nspm, c.min_firmness, c.name) == (1234.0, 0.1, "skyhook")
    assert make_controller("passive_firm", agents_dir=tmp_path).firmness == 1.0
    assert make_controller("passive_soft", agents_dir=tmp_path).firmness == 0.0
    assert make_controller("passive_nominal", agents_dir=tmp_path).firmness is None
    (tmp_path / "groundhook.yaml").write_text("c_gnd: 100.0\n")
    with pytest.raises(ConfigError, match="groundhook.yaml.*unknown key"):
        make_controller("groundhook", agents_dir=tmp_path)
    (tmp_path / "add.yaml").write_text("max_firmness: soft\n")
    with pytest.raises(ConfigError, match="max_firmness"):
        make_controller("add", agents_dir=tmp_path)
    with pytest.raises(ValueError, match="unknown controller"):
        make_controller("no_such_law")


def test_a_missing_gains_file_is_an_error(tmp_path: Path) -> None:
    """A law never silently runs on its untuned defaults."""
    with pytest.raises(ConfigError, match="hybrid.*no gains file"):
        make_controller("hybrid", agents_dir=tmp_path)
    with pytest.raises(ConfigError, match="skyhook.*no gains file"):
        resolve_controllers(["skyhook"], agents_dir=tmp_path)
    # explicit gains need no file; the passive settings have none
    assert make_controller("skyhook", {"c_sky_nspm": 900.0}, agents_dir=tmp_path).c_sky_nspm == 900.0
    assert make_controller("passive_nominal", agents_dir=tmp_path).firmness is None


def test_reference_is_always_first() -> None:
    assert list(resolve_controllers(["skyhook"])) == [REFERENCE, "skyhook"]
    assert list(resolve_controllers(None)) == list(DEFAULT_CONTROLLERS)


# --------------------------------------------------------------------------- runs
def test_workers_give_identical_numbers(runs) -> None:
    one, two = runs
    assert one.controllers == two.controllers == tuple(CONTROLLERS)
    assert one.metrics == two.metrics  # exact, every metric of every episode
    assert one.relative_pct.keys() == two.relative_pct.keys()
    assert one.failures == two.failures == {}
    for name in one.scenarios:
        for c in CONTROLLERS:
            assert all(math.isfinite(one.metrics[c][name.name][k]) for k in METRIC_KEYS)


def test_relative_to_passive_nominal(runs) -> None:
    result, _ = runs
    for sc in result.scenarios:
        assert all(v == 0.0 for v in result.relative_pct[REFERENCE][sc.name].values())
        m, ref = result.metrics["skyhook_on_off"][sc.name], result.metrics[REFERENCE][sc.name]
        assert result.relative_pct["skyhook_on_off"][sc.name]["wk_rms_mps2"] == pytest.approx(
            100 * (m["wk_rms_mps2"] / ref["wk_rms_mps2"] - 1))
    for split in ("tuning", "validation", "test", "all"):
        agg = result.aggregates[split]
        names = [s.name for s in result.scenarios if split in ("all", s.split)]
        assert agg[REFERENCE]["n_scenarios"] == len(names)
        assert all(v == 0.0 for v in agg[REFERENCE]["mean_relative_pct"].values())
        expected = np.mean([result.relative_pct["skyhook_on_off"][n]["vdv_mps175"] for n in names])
        assert agg["skyhook_on_off"]["mean_relative_pct"]["vdv_mps175"] == pytest.approx(expected)
        expected = np.mean([result.metrics["skyhook_on_off"][n]["wk_rms_mps2"] for n in names])
        assert agg["skyhook_on_off"]["mean"]["wk_rms_mps2"] == pytest.approx(expected)


def test_outputs_are_written(runs, tmp_path: Path) -> None:
    result, _ = runs
    written = write_results(result, tmp_path / "out")
    out = tmp_path / "out"
    doc = json.loads((out / "results.json").read_text())
    assert doc["controllers"] == CONTROLLERS and doc["reference"] == REFERENCE
    assert doc["metrics"]["skyhook_on_off"]["hump_30kmh"]["wk_rms_mps2"] == pytest.approx(
        result.metrics["skyhook_on_off"]["hump_30kmh"]["wk_rms_mps2"])
    assert set(doc["aggregates"]) == {"tuning", "validation", "test", "all"}
    # the passive front per split, the front-relative gains with intervals, the signal class of each row
    assert set(doc["passive_front"]) == {"tuning", "validation", "test"} and doc["report_split"] == "test"
    assert doc["bootstrap"] == runs[0].bootstrap == {"seed": 12, "n_resamples": 300}  # the fixture's, not the default
    gain = doc["front_gains"]["test"]["skyhook_on_off"]["aw_gain_pts"]
    assert {"mean", "ci_lo", "ci_hi", "n", "compared", "travel_vs_compared_pct", "flag"} <= set(gain)
    assert gain["n"] == 2 and gain["ci_lo"] <= gain["mean"] <= gain["ci_hi"]
    assert doc["signals"]["skyhook_on_off"]["signal_class"] == "accelerometers+ride_height"
    assert doc["signals"][REFERENCE]["signals"] == []
    assert doc["vs_reference"]["test"]["skyhook_on_off"]["wk_rms_mps2"]["n"] == 3
    assert "sweep_short" in doc["transmissibility"]
    with (out / "results.csv").open(newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == len(CONTROLLERS) * len(result.scenarios)
    header = list(rows[0])
    for m in METRICS:
        assert m.key in header and f"{m.key} vs {REFERENCE} [%]" in header
    assert float(rows[0]["wk_rms_mps2"]) > 0
    summary = (out / "summary.md").read_text()
    assert "## tuning" in summary and "## test" in summary and f"| {REFERENCE} |" in summary
    assert summary.index("## test") < summary.index("## validation") < summary.index("## tuning")
    assert "| skyhook_on_off | accelerometers+ride_height |" in summary
    pngs = sorted(p.name for p in out.glob("*.png"))
    assert pngs == ["bars_test.png", "hump_hump_30kmh.png", "pareto_test.png", "pareto_tuning.png",
                    "pareto_validation.png", "transmissibility_sweep_short.png"]
    for p in pngs:
        assert (out / p).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and (out / p).stat().st_size > 5000
    with np.load(out / "traces.npz") as traces:
        assert traces[f"hump_30kmh/{REFERENCE}/acc_sprung_mps2"].size == round(2.5 * 200)
    assert all(p.is_file() for p in written)


def test_scenario_helpers() -> None:
    sc = Scenario(name="s", split="test", kind="step", speed_mps=10.0, height_m=0.05, duration_s=2.0)
    assert sc.lead_in == pytest.approx(10.0) and sc.n_steps(200.0) == 400  # default lead-in: 1 s
    assert sc.road_profile().height(100.0) == pytest.approx(0.05)


# --------------------------------------------------------------------------- CLI
def test_cli_usage_errors_exit_2(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["benchmark", "--controllers", "passive_nominal", "no_such_law"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "unknown controller" in err and "no_such_law" in err
    assert main(["benchmark", "--suite", str(tmp_path / "missing.yaml")]) == 2
    assert "missing.yaml" in capsys.readouterr().err
    assert main(["benchmark", "--workers", "0"]) == 2


def test_cli_runs_the_ci_suite(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """The test split with the default front (11 + 22 settings; cached in --cache-dir): the printed
    table is the front-relative one."""
    out = tmp_path / "bench"
    args = ["benchmark", "--suite", "ci", "--split", "test", "--controllers", "passive_firm", "--fidelity", "reduced",
            "--workers", "2", "--out", str(out), "--cache-dir", str(tmp_path / "cache")]
    assert main(args) == 0
    printed = capsys.readouterr().out
    assert "## test: gains vs the passive Pareto front" in printed and "## tuning" not in printed
    assert "| passive_firm | none |" in printed and f"| {REFERENCE} | none |" in printed and "elapsed" in printed
    assert (out / "results.json").is_file() and (out / "pareto_test.png").is_file()
    doc = json.loads((out / "results.json").read_text())
    assert len(doc["passive_front"]["test"]["settings"]) == 11 + 22 + 1
    assert len(list((tmp_path / "cache").glob("front-*.json"))) == 1
    # a second run reads the front from the cache: the same numbers, and the same results.json record
    assert main([*args, "--quiet"]) == 0
    again = json.loads((out / "results.json").read_text())
    assert again["front_gains"] == doc["front_gains"] and again["front_metrics"] == doc["front_metrics"]


CUSTOM = """
import numpy as np


class HalfFirm:
    \"\"\"A fixed setting of its own: every valve at ``firmness``.\"\"\"

    signals = ()  # reads nothing

    def __init__(self, firmness=0.5, name="half_firm"):
        self.firmness, self.name = firmness, name

    def reset(self, env, dt_s):
        self._action = np.full(env.action_space.shape, 2 * self.firmness - 1, dtype=np.float32)

    def act(self, obs, info):
        return self._action


class Peeker(HalfFirm):
    signals = ("accelerometers",)

    def act(self, obs, info):
        info["tyre_force_n"]  # a true state it did not declare
        return self._action
"""


def test_cli_custom_controller_by_import_path(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                              monkeypatch: pytest.MonkeyPatch) -> None:
    """--controller module:Class with --gains: the class is built with the gains and benchmarked; a
    controller that reads an undeclared signal is rejected (exit 2, the entry named)."""
    (tmp_path / "my_controllers.py").write_text(CUSTOM)
    (tmp_path / "gains.yaml").write_text("firmness: 0.3\nname: my_law\n")
    monkeypatch.chdir(tmp_path)
    monkeypatch.syspath_prepend(str(tmp_path))
    out = tmp_path / "bench"
    base = ["benchmark", "--suite", "ci", "--split", "validation", "--controllers", "passive_nominal",
            "--fidelity", "reduced", "--workers", "1", "--no-front", "--out", str(out)]
    assert main([*base, "--controller", "my_controllers:HalfFirm", "--gains", "gains.yaml"]) == 0
    doc = json.loads((out / "results.json").read_text())
    assert doc["controllers"] == [REFERENCE, "my_law"] and doc["signals"]["my_law"]["signal_class"] == "none"
    assert "| my_law | none |" in capsys.readouterr().out
    assert main([*base, "--controller", "my_controllers:Peeker"]) == 2
    err = capsys.readouterr().err
    assert "info['tyre_force_n']" in err and "rejected" in err and err.count("\n") == 1
    assert main([*base, "--controller", "my_controllers:Nope"]) == 2
    assert "has no attribute" in capsys.readouterr().err
    assert main([*base, "--controller", "not a path"]) == 2
    assert main([*base, "--gains", "gains.yaml"]) == 2  # gains without a controller


# --------------------------------------------------------------------------- one scenario type
def test_one_scenario_type_for_suites_training_and_env() -> None:
    """Suites, the training evaluation roads and the env's reset share shockenv.scenario.Scenario."""
    from shockenv.agents.training import DEFAULT_EVAL_SCENARIOS, RunSettings, load_train_config
    from shockenv.envs import MonoShockEnv

    assert all(type(s) is Scenario for s in load_suite("ci").scenarios)
    assert all(type(s) is Scenario for s in DEFAULT_EVAL_SCENARIOS)
    assert all(type(s) is Scenario for s in load_train_config(algo="ppo").run.eval_scenarios)
    # a training road needs a fixed road and runs the env's whole episode
    with pytest.raises(ValueError, match=r"eval_scenarios\[0\].*road_seed = None"):
        RunSettings(eval_scenarios=(Scenario(name="r", road_class="C", speed_mps=20.0),))
    with pytest.raises(ValueError, match=r"eval_scenarios\[0\].*duration_s = 2.0"):
        RunSettings(eval_scenarios=(Scenario(name="r", road_class="C", road_seed=1, speed_mps=20.0, duration_s=2.0),))
    # a suite needs a split; a suite file cannot hold a road profile object
    with pytest.raises(ValueError, match="split = None"):
        load_suite({"name": "t", "scenarios": [{"name": "r", "kind": "iso8608", "road_class": "C", "road_seed": 1,
                                                "speed_mps": 20.0}]})
    with pytest.raises(ConfigError, match=r"scenarios\[0\]\.profile"):
        load_suite({"name": "t", "scenarios": [{"name": "r", "split": "tuning", "speed_mps": 20.0, "profile": "x"}]})
    # the env drives a scenario of any kind through its reset options: the same road as the benchmark's
    hump = load_suite("ci")["hump_30kmh"]
    env = MonoShockEnv(fidelity="reduced", episode_duration_s=hump.duration_s)
    env.reset(seed=hump.seed, options=hump.options)
    x = np.linspace(0.0, 15.0, 31)
    np.testing.assert_array_equal(env.unwrapped.core.profiles[0].height(x), hump.road_profile().height(x))
    iso = DEFAULT_EVAL_SCENARIOS[1]
    assert iso.options == {"road_class": "C", "road_seed": 1, "speed_mps": 20.0}
    env.close()


def test_scenario_errors_name_the_field() -> None:
    with pytest.raises(ValueError, match=r"scenario 'p': length_m = None: is required for kind 'pothole'"):
        Scenario(name="p", kind="pothole", speed_mps=10.0, depth_m=0.05)
    with pytest.raises(ValueError, match=r"road_class = 'Z'"):
        Scenario(speed_mps=10.0, road_class="Z")
    with pytest.raises(ValueError, match=r"speed_mps = 0.0"):
        Scenario(speed_mps=0.0, road_class="C")
    with pytest.raises(ValueError, match=r"road_seed = 1.5"):
        Scenario(speed_mps=10.0, road_class="C", road_seed=1.5)
    with pytest.raises(ValueError, match="profile = None: is required"):
        Scenario(speed_mps=10.0, kind="profile")
    # numpy scalars are numbers
    sc = Scenario(speed_mps=np.float32(20.0), road_class="C", road_seed=np.int64(2), seed=np.int64(1))
    assert (type(sc.speed_mps), type(sc.road_seed), type(sc.seed)) == (float, int, int)


# --------------------------------------------------------------------------- safe output
def test_results_replace_the_directory_whole(runs, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """A write that fails halfway (an exception, Ctrl-C, SIGTERM) leaves the previous results
    exactly as they were and no temporary files; a finished one replaces them whole (stale
    files go); a second run on the same directory is refused while the first holds it."""
    import os
    import signal

    from shockenv import _output

    result, _ = runs
    out = tmp_path / "out"
    write_results(result, out)
    (out / "stale_from_an_earlier_run.png").write_bytes(b"old")
    before = {p.name: p.read_bytes() for p in out.iterdir()}

    import shockenv.agents.benchmark.plots as bm_plots

    real = bm_plots.plot_bars
    for kind in ("error", "sigterm"):
        def failing(*args, **kwargs):
            real(*args, **kwargs)  # results.json, the CSV and the first plot are already written
            if kind == "sigterm":
                os.kill(os.getpid(), signal.SIGTERM)
            raise RuntimeError("disk full")

        monkeypatch.setattr(bm_plots, "plot_bars", failing)
        with pytest.raises(KeyboardInterrupt if kind == "sigterm" else RuntimeError):
            write_results(result, out)
        assert {p.name: p.read_bytes() for p in out.iterdir()} == before, kind
        assert sorted(p.name for p in tmp_path.iterdir()) == ["out"], kind  # no temp dir, no lock left
    monkeypatch.setattr(bm_plots, "plot_bars", real)

    with _output.lock(out):  # another run holds it: simulate with a lock file of a live process
        pass
    (tmp_path / ".out.lock").write_text(f"{__import__('socket').gethostname()} {os.getppid()}\n")
    with pytest.raises(_output.OutputBusy, match="in use by another run"):
        write_results(result, out)
    assert main(["benchmark", "--suite", "ci", "--out", str(out), "--workers", "1"]) == 2  # refused before running
    (tmp_path / ".out.lock").unlink()

    write_results(result, out)
    assert not (out / "stale_from_an_earlier_run.png").exists()
    assert (out / _output.MARKER).is_file() and (out / "results.json").is_file()
