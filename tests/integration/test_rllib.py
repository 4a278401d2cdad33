"""The RLlib engine end to end: `shockenv train --engine rllib` (1 tiny PPO iteration on a local Ray
instance) -> run directory -> RLlibController -> `shockenv evaluate`. Skipped without the rllib
extra; .ci/rllib_smoke runs it in a venv with ray[rllib] and gymnasium 1.2.2."""

from __future__ import annotations

import csv
import json
import math

import numpy as np
import pytest

pytest.importorskip("ray.rllib")
torch = pytest.importorskip("torch")

from shockenv.agents import rollout  # noqa: E402
from shockenv.agents.rllib import is_rllib_run, load_rllib_config, load_rllib_run  # noqa: E402
from shockenv.agents.rllib.policy import load_rllib_run_config  # noqa: E402
from shockenv.cli import main  # noqa: E402
from shockenv.envs.observation import obs_signals  # noqa: E402

#: 2 cars x 100 steps = one 200-step train batch per iteration, episodes of 0.5 s (100 steps)
TINY = ["--set", "env_kwargs.episode_duration_s=0.5", "--set", "env_runners.num_env_runners=0",
        "--set", "env_runners.num_envs_per_env_runner=2", "--set", "env_runners.rollout_fragment_length=100",
        "--set", "training.train_batch_size_per_learner=200", "--set", "training.minibatch_size=100",
        "--set", "training.num_epochs=1", "--set", "run.num_cpus=2"]


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("rllib_runs")
    assert main(["train", "--engine", "rllib", "--algo", "ppo", "--iterations", "1", "--out", str(out),
                 "--name", "ppo_tiny", "--no-progress", *TINY]) == 0
    return out / "ppo_tiny"


def test_run_directory_holds_config_checkpoint_and_throughput_curve(run_dir) -> None:
    assert is_rllib_run(run_dir)
    assert not any(p.name.endswith(".partial") for p in run_dir.parent.iterdir())  # renamed into place
    cfg, env_cfg, record = load_rllib_run_config(run_dir)
    expected = load_rllib_config(algo="ppo", overrides=[a for a in TINY if a != "--set"], iterations=1)
    assert cfg == expected  # config.yaml holds exactly the resolved config
    assert env_cfg == expected.env_config()
    assert (run_dir / record["module"]).is_dir()
    with (run_dir / "learning_curve.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == 1 and int(rows[0]["iteration"]) == 1
    assert float(rows[0]["env_steps"]) == 200.0  # one train batch: 2 cars x 100 steps
    rate = float(rows[0]["env_steps_per_s"])
    assert math.isfinite(rate) and rate > 0
    assert math.isclose(rate, 200.0 / float(rows[0]["iteration_s"]), rel_tol=1e-4)
    assert (run_dir / "learning_curve.png").stat().st_size > 0
    assert record["iterations"] == 1 and record["env_steps"] == 200.0


def test_controller_acts_with_the_gaussian_mean_and_declares_the_observation_signals(run_dir) -> None:
    from ray.rllib.core.columns import Columns

    ctrl = load_rllib_run(run_dir)
    assert ctrl.name == "rllib_ppo"
    assert ctrl.signals == obs_signals(ctrl.env_config) == ("accelerometers", "ride_height")
    obs = np.random.default_rng(0).normal(size=(8, 3)).astype(np.float32) * 3.0
    n_act = ctrl.module.action_space.shape[0]
    for o in obs:
        with torch.no_grad():
            logits = ctrl.module.forward_inference({Columns.OBS: torch.as_tensor(o[None])})[Columns.ACTION_DIST_INPUTS]
        mean = logits.numpy()[0, :n_act]  # a diagonal Gaussian's inputs: means, then log-stds
        # on the [-1, 1] action box, unsquashing is the identity after clipping
        np.testing.assert_allclose(ctrl.act(o, {}), np.clip(mean, -1.0, 1.0), rtol=0, atol=1e-6)


def test_sac_controller_acts_with_the_squashed_mean(tmp_path) -> None:
    from ray.rllib.core.columns import Columns

    assert main(["train", "--engine", "rllib", "--algo", "sac", "--iterations", "1", "--out", str(tmp_path), "--name",
                 "sac_tiny", "--no-progress", *TINY[:8], "--set", "run.num_cpus=2",
                 "--set", "training.num_steps_sampled_before_learning_starts=50",
                 "--set", "training.train_batch_size_per_learner=32"]) == 0
    ctrl = load_rllib_run(tmp_path / "sac_tiny")
    assert ctrl.name == "rllib_sac" and ctrl.signals == ("accelerometers", "ride_height")
    n_act = ctrl.module.action_space.shape[0]
    for o in np.random.default_rng(1).normal(size=(8, 3)).astype(np.float32) * 3.0:
        with torch.no_grad():
            logits = ctrl.module.forward_inference({Columns.OBS: torch.as_tensor(o[None])})[Columns.ACTION_DIST_INPUTS]
        # the tanh-squashed Gaussian's deterministic action: tanh of its mean (bounds [-1, 1])
        np.testing.assert_allclose(ctrl.act(o, {}), np.tanh(logits.numpy()[0, :n_act]), rtol=0, atol=1e-6)


def test_rollout_is_deterministic_and_in_the_action_box(run_dir) -> None:
    ctrl = load_rllib_run(run_dir)
    env = ctrl.make_env()
    options = {"road_class": "C", "speed_mps": 20.0, "road_seed": 1}
    a = rollout(env, ctrl, seed=0, options=options)
    b = rollout(env, load_rllib_run(run_dir), seed=0, options=options)
    env.close()
    assert a.actions.shape == (100, 2)
    assert np.all(np.abs(a.actions) <= 1.0)
    np.testing.assert_array_equal(a.actions, b.actions)
    np.testing.assert_array_equal(a.rewards, b.rewards)


def test_shockenv_evaluate_benchmarks_the_rllib_run(run_dir, tmp_path) -> None:
    out = tmp_path / "eval"
    assert main(["evaluate", str(run_dir), "--suite", "ci", "--split", "test", "--controllers", "passive_nominal",
                 "--workers", "2", "--no-progress", "--out", str(out)]) == 0  # workers: the controller pickles
    results = json.loads((out / "results.json").read_text())
    text = json.dumps(results)
    assert "rllib_ppo" in text and "passive_nominal" in text
    assert main(["evaluate", str(run_dir), "--suite", "ci", "--best", "--no-progress"]) == 2  # no best checkpoint
