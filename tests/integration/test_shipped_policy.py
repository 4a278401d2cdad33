"""The shipped policy (agents/policies/ppo/): it loads, it is what configs/train/ppo.yaml trains,
and re-driving held-out scenarios reproduces the benchmark results shipped with it."""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import pytest

pytest.importorskip("stable_baselines3")

from shockenv.agents import rollout  # noqa: E402
from shockenv.agents.benchmark import episode_metrics, load_suite  # noqa: E402
from shockenv.agents.sb3_policy import load_run  # noqa: E402
from shockenv.agents.training import load_train_config  # noqa: E402
from shockenv.envs import MonoShockEnv, make_config  # noqa: E402

POLICY = Path(__file__).resolve().parents[2] / "agents" / "policies" / "ppo"


def test_the_shipped_policy_is_found_by_name():
    """Installed or checked out, ``load_run("ppo")`` finds the same files through the package."""
    from shockenv.agents.sb3_policy import resolve_run_dir
    assert resolve_run_dir("ppo").resolve() == POLICY.resolve()
    with pytest.raises(FileNotFoundError, match="no shipped policy named 'nope'"):
        resolve_run_dir("nope")


@pytest.fixture(scope="module")
def shipped():
    return load_run(POLICY)


#: what changed in the default physics since the shipped policy was trained: the floating-piston
#: seal term went from 300 to 100 N s/m (solver v2, issue 11), which the run directory keeps as it
#: was trained; and the chambers' continuity became mass-conserving (FluidParams.continuity), which
#: its record (re-driven at ef2a156) uses. It will be retrained on the current default (issue 13).
TRAINED_SEAL_NSPM = 300.0


def test_shipped_policy_is_the_shipped_config(shipped):
    """Same hyperparameters and env as configs/train/ppo.yaml (only the seed is the run's), but
    for the seal term of the damper it was trained on, which the run directory records."""
    train_cfg = shipped.train_config
    assert train_cfg == load_train_config(algo="ppo", seed=train_cfg.seed)
    expected = train_cfg.env_config()
    damper = expected.damper
    trained = replace(damper, floating_piston=replace(damper.floating_piston, viscous_friction_nspm=TRAINED_SEAL_NSPM))
    assert shipped.env_config.damper.floating_piston.viscous_friction_nspm == TRAINED_SEAL_NSPM
    assert shipped.env_config == replace(expected, damper=trained)


@pytest.mark.parametrize("scenario", ["iso_C_20mps_s2", "pothole_30kmh"])
def test_shipped_results_are_reproduced(shipped, scenario):
    """The shipped benchmark (full fidelity, agents/policies/ppo/benchmark/, re-recorded with
    solver v2) holds what the policy does now, to 1e-6."""
    results = json.loads((POLICY / "benchmark" / "results.json").read_text())
    name = "sb3_ppo"  # `shockenv evaluate ppo --suite v1 --split test --fidelity full`
    expected = results["metrics"][name][scenario]
    sc = load_suite("v1")[scenario]  # the suite the record was made on
    env = MonoShockEnv(config=make_config(shipped.env_config, fidelity="full", episode_duration_s=sc.duration_s,
                                          overrides=["reward.normalise_by=none",
                                                     "reward.relative_to_passive=false"]))
    episode = rollout(env, shipped, seed=sc.seed, options={"road_profile": sc.road_profile(), "speed_mps": sc.speed_mps},
                      scenario_name=scenario)
    got = episode_metrics(episode, env.unwrapped.config.vehicle.static_tyre_force_n)
    for key in ("wk_rms_mps2", "tyre_load_rms_rel"):
        assert got[key] == pytest.approx(expected[key], rel=1e-6), key
