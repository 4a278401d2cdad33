"""The shipped policies without preview (agents/policies/ppo/, agents/policies/sac/): each loads
by name, reads measurable signals only, is what its config trains, and re-driving test scenarios
through ``shockenv evaluate`` reproduces the benchmark it ships with."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

pytest.importorskip("stable_baselines3")

from shockenv.agents.benchmark import load_suite  # noqa: E402
from shockenv.agents.evaluate import run as evaluate  # noqa: E402
from shockenv.agents.sb3_policy import load_run, resolve_run_dir  # noqa: E402
from shockenv.agents.training import load_train_config  # noqa: E402
from shockenv.envs.observation import obs_signals  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
#: shipped name -> the config that trains it
SHIPPED = {"ppo": "ppo_sensors.yaml", "sac": "sac_sensors.yaml"}
SIGNALS = ("accelerometers", "ride_height", "valve_position")


@pytest.fixture(scope="module", params=sorted(SHIPPED))
def shipped(request):
    return request.param, load_run(ROOT / "agents" / "policies" / request.param)


def test_found_by_name_and_reads_measurable_signals_only(shipped):
    name, run = shipped
    assert resolve_run_dir(name).resolve() == (ROOT / "agents" / "policies" / name).resolve()
    assert obs_signals(run.env_config) == SIGNALS
    assert run.signals == SIGNALS
    with pytest.raises(FileNotFoundError, match="no shipped policy named 'nope'"):
        resolve_run_dir("nope")


def test_is_the_shipped_config(shipped):
    """The run's config is its file in configs/train/ (only the seed is the run's)."""
    name, run = shipped
    cfg = run.train_config
    assert cfg.algo == name
    assert cfg == load_train_config(ROOT / "configs" / "train" / SHIPPED[name], algo=name, seed=cfg.seed)


@pytest.mark.parametrize("scenario", ["iso_C_20mps_r30700", "test_pothole_0"])
def test_shipped_results_are_reproduced(shipped, scenario):
    """benchmark/ (``shockenv evaluate`` on suite quick, split test, full fidelity) holds what the
    policy does now, to 1e-6, through the same path."""
    name, run = shipped
    policy = ROOT / "agents" / "policies" / name
    results = json.loads((policy / "benchmark" / "results.json").read_text())
    label = f"sb3_{name}_s{run.train_config.seed}"
    expected = results["metrics"][label][scenario]
    sc = load_suite("quick")[scenario]
    got = evaluate(policy, scenarios=[sc], controllers=["passive_nominal"], fidelity="full", write=False,
                   progress=False, front=False)
    m = got.metrics[f"sb3_{name}"][scenario]
    for key in ("wk_rms_mps2", "tyre_load_rms_rel", "travel_peak_m"):
        assert m[key] == pytest.approx(expected[key], rel=1e-6), key


SEED_SUMMARIES = sorted(str(p.parent.relative_to(ROOT)) for p in ROOT.glob("agents/policies/*/*/seeds.json"))


@pytest.mark.parametrize("folder", SEED_SUMMARIES)
def test_shipped_seed_summaries_follow_from_the_shipped_results(folder):
    """Every shipped seeds.json (ppo, ppo_preview, sac; test and held-out cars) is the family gain
    that ``shockenv evaluate`` computes from the results.json beside it."""
    import types

    from shockenv.agents.benchmark.stats import N_RESAMPLES, SEED
    from shockenv.agents.evaluate import _seed_split, seed_front_gains

    d = ROOT / folder
    res = json.loads((d / "results.json").read_text())
    shipped_fg = json.loads((d / "seeds.json").read_text())
    view = types.SimpleNamespace(metrics=res["metrics"], front_metrics=res["front_metrics"], front=res["passive_front"],
                                 front_gains=res["front_gains"], controllers=tuple(res["controllers"]),
                                 aggregates=res["aggregates"], law_fronts=res.get("law_fronts", {}),
                                 law_front_metrics=res.get("law_front_metrics", {}),
                                 # results written before the benchmark recorded its bootstrap used the defaults
                                 bootstrap=res.get("bootstrap", {"seed": SEED, "n_resamples": N_RESAMPLES}))
    fg = seed_front_gains(view, shipped_fg["runs"], _seed_split(view))
    assert json.loads(json.dumps(fg)) == shipped_fg  # the same resamples: the same numbers
