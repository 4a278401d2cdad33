"""The shipped road-preview policy (agents/policies/ppo_preview/): it loads by name, it reads
measurable signals only, it is what configs/train/ppo_preview.yaml trains, and re-driving test
scenarios through ``shockenv evaluate`` reproduces the benchmark it ships with."""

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
POLICY = ROOT / "agents" / "policies" / "ppo_preview"


@pytest.fixture(scope="module")
def shipped():
    return load_run(POLICY)


def test_found_by_name_and_reads_measurable_signals_only(shipped):
    assert resolve_run_dir("ppo_preview").resolve() == POLICY.resolve()
    assert obs_signals(shipped.env_config) == ("accelerometers", "ride_height", "preview")
    assert shipped.signals == ("accelerometers", "ride_height", "preview")


def test_is_the_shipped_config(shipped):
    """The run's config is configs/train/ppo_preview.yaml (only the seed is the run's)."""
    cfg = shipped.train_config
    assert cfg == load_train_config(ROOT / "configs" / "train" / "ppo_preview.yaml", algo="ppo", seed=cfg.seed)


@pytest.mark.parametrize("scenario", ["iso_C_20mps_r30700", "test_pothole_0"])
def test_shipped_results_are_reproduced(shipped, scenario):
    """benchmark/ (``shockenv evaluate`` on suite quick, split test, full fidelity) holds what the
    policy does now, to 1e-6, through the same path."""
    results = json.loads((POLICY / "benchmark" / "results.json").read_text())
    name = next(c for c in results["controllers"] if c.startswith("sb3_ppo") and c.endswith(f"s{shipped.train_config.seed}"))
    expected = results["metrics"][name][scenario]
    sc = load_suite("quick")[scenario]
    got = evaluate(POLICY, scenarios=[sc], controllers=["passive_nominal"], fidelity="full", write=False,
                   progress=False, front=False)
    m = got.metrics["sb3_ppo"][scenario]
    for key in ("wk_rms_mps2", "tyre_load_rms_rel", "travel_peak_m"):
        assert m[key] == pytest.approx(expected[key], rel=1e-6), key
