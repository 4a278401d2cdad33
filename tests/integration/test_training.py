"""Smoke test of the SB3 pipeline: scripts/train.py (PPO, SAC) -> load_run -> rollout -> scripts/evaluate.py.

Tiny budgets (2,000 timesteps on 2 cars, 0.5 s episodes, reduced fidelity, small networks),
so this checks the plumbing and the run directory, not learning.
"""

from __future__ import annotations

import importlib.util
import json
import math
import zipfile
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("stable_baselines3")

from shockenv.agents import rollout  # noqa: E402
from shockenv.agents.sb3_policy import SB3Controller, load_run, load_run_config  # noqa: E402
from shockenv.agents.training import TrainConfig, load_train_config  # noqa: E402
from shockenv.config import ConfigError  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
TINY = {"hyperparams.policy_kwargs": "dict(net_arch=[32, 32])", "env_kwargs.episode_duration_s": 0.5,
        "run.eval_freq": 1000, "run.checkpoint_freq": 1000}
TINY_ALGO = {"ppo": {"n_steps": 256, "batch_size": 64, "n_epochs": 2},
             "sac": {"learning_starts": 500, "batch_size": 64, "gradient_steps": 1, "buffer_size": 5000}}
#: the oracle-signal recipes, trained from scratch: the smallest runs of the SB3 path
ORACLE = {algo: ROOT / "configs" / "train" / f"{algo}_oracle.yaml" for algo in ("ppo", "sac")}
SCENARIO = {"name": "iso_C_20mps_s2_short", "split": "validation", "kind": "iso8608", "road_class": "C",
            "road_seed": 2, "speed_mps": 20.0, "duration_s": 0.5}


def _script(name: str):
    spec = importlib.util.spec_from_file_location(f"_shockenv_script_{name}", ROOT / "scripts" / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def saved_data(model_zip: Path) -> dict:
    """The attributes an SB3 model zip stores as JSON (its ``data`` entry)."""
    with zipfile.ZipFile(model_zip) as z:
        return json.loads(z.read("data"))


@pytest.fixture(scope="module")
def train_script():
    return _script("train")


@pytest.fixture(scope="module", params=["ppo", "sac"])
def trained(request, train_script, tmp_path_factory):
    algo = request.param
    config = load_train_config(ORACLE[algo], algo=algo, overrides={**TINY, **TINY_ALGO[algo]}, seed=3, n_envs=2,
                               total_timesteps=2000, fidelity="reduced")
    run_dir = train_script.run(config, tmp_path_factory.mktemp(f"runs_{algo}"))
    return algo, config, run_dir


def test_run_directory(trained):
    algo, config, run_dir = trained
    assert run_dir.name.startswith(f"{algo}_") and run_dir.name.endswith("_s3")
    for name in ("model.zip", "vecnormalize.pkl", "config.yaml", "eval.json", "learning_curve.png", "monitor.csv"):
        assert (run_dir / name).is_file(), name
    assert (run_dir / "best" / "best_model.zip").is_file()
    assert (run_dir / "eval" / "evaluations.npz").is_file()
    assert any((run_dir / "checkpoints").glob("*.zip"))
    assert any((run_dir / "tb").rglob("events.out.tfevents.*"))
    assert (run_dir / "learning_curve.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    # TensorBoard logged, yet no saved model names its directory (inside the run's .partial one)
    saved = [run_dir / "model.zip", run_dir / "best" / "best_model.zip", *(run_dir / "checkpoints").glob("*.zip")]
    for zipped in saved:
        assert saved_data(zipped)["tensorboard_log"] is None, zipped

    train_cfg, env_cfg = load_run_config(run_dir)
    assert train_cfg == config
    assert env_cfg.fidelity == "reduced" and env_cfg.episode_duration_s == 0.5

    ev = json.loads((run_dir / "eval.json").read_text())
    assert ev["training"]["timesteps"] >= 2000
    ctrls = ev["controllers"]
    assert set(ctrls) == {"passive_nominal", "skyhook", f"sb3_{algo}"}
    assert ctrls["passive_nominal"]["ratio_vs_passive_nominal"]["wk_rms_mps2"] == pytest.approx(1.0)
    for row in ctrls.values():
        assert set(row["per_scenario"]) == {s.name for s in config.run.eval_scenarios}
        for key in ("wk_rms_mps2", "tyre_load_rms_rel"):
            assert math.isfinite(row["mean"][key]) and row["mean"][key] > 0
            assert math.isfinite(row["ratio_vs_passive_nominal"][key])


def test_load_run_and_rollout(trained):
    algo, _, run_dir = trained
    ctrl = load_run(run_dir)
    assert isinstance(ctrl, SB3Controller) and ctrl.name == f"sb3_{algo}"
    assert ctrl.vecnormalize is not None and not ctrl.vecnormalize.training
    env = ctrl.make_env()
    options = {"road_class": "C", "speed_mps": 20.0, "road_seed": 1}
    ep = rollout(env, ctrl, seed=0, options=options)
    assert ep.rewards.size == 100  # 0.5 s at 200 Hz
    assert ep.actions.shape == (100, env.action_space.shape[0])
    assert np.all(np.abs(ep.actions) <= 1.0) and np.isfinite(ep.return_)
    again = rollout(env, load_run(run_dir), seed=0, options=options)
    np.testing.assert_array_equal(ep.actions, again.actions)  # deterministic policy
    # the final evaluation in eval.json is the same rollout of the same saved policy
    ev = json.loads((run_dir / "eval.json").read_text())
    assert ev["controllers"][ctrl.name]["per_scenario"]["iso_C_20mps_s1"]["return"] == pytest.approx(ep.return_)
    best = load_run(run_dir, checkpoint="best/best_model.zip")
    assert best.vecnormalize is not None
    env.close()


def test_evaluation_metrics_during_training_are_those_of_the_best_model(trained):
    """eval/metrics.npz: at the evaluation that saved best/, the recorded Wk and tyre r.m.s. per
    road equal a fresh rollout of best/; its passive-nominal reference is eval.json's."""
    _, config, run_dir = trained
    with np.load(run_dir / "eval" / "metrics.npz") as m:
        metrics = {k: m[k] for k in m.files}
    with np.load(run_dir / "eval" / "evaluations.npz") as e:
        returns = e["results"].mean(axis=1)
    scenarios = config.run.eval_scenarios
    assert metrics["wk_rms_mps2"].shape == (returns.size, len(scenarios))
    best_row = int(np.argmax(returns))  # EvalCallback keeps the first of equal maxima too
    best = load_run(run_dir, checkpoint="best/best_model.zip")
    env = best.make_env()
    ev = json.loads((run_dir / "eval.json").read_text())
    from shockenv.agents.training import episode_summary

    # not bitwise: the vector env and the controller normalise float32 observations apart, and
    # the error-controlled solver's step sequence follows those last-digit action differences
    # (measured up to ~1e-5 relative)
    for j, sc in enumerate(scenarios):
        got = episode_summary(rollout(env, best, seed=sc.seed, options=sc.options),
                              env.config.vehicle.static_tyre_force_n)
        assert metrics["wk_rms_mps2"][best_row, j] == pytest.approx(got["wk_rms_mps2"], rel=1e-4)
        assert metrics["tyre_load_rms_rel"][best_row, j] == pytest.approx(got["tyre_load_rms_rel"], rel=1e-4)
        ref = ev["controllers"]["passive_nominal"]["per_scenario"][sc.name]["wk_rms_mps2"]
        assert metrics["reference_wk_rms_mps2"][j] == pytest.approx(ref, rel=1e-12)
    env.close()


def test_a_run_can_keep_its_best_checkpoint(train_script, tmp_path):
    """run.keep_checkpoint = best: model.zip and its statistics are the evaluation callback's best,
    the last step's policy moves to final/, and eval.json evaluates the kept policy and says which."""
    overrides = {**TINY, **TINY_ALGO["ppo"], "run.eval_freq": 500, "run.keep_checkpoint": "best"}
    config = load_train_config(ORACLE["ppo"], algo="ppo", overrides=overrides, seed=4, n_envs=2,
                               total_timesteps=2048, fidelity="reduced")
    run_dir = train_script.run(config, tmp_path)
    assert (run_dir / "model.zip").read_bytes() == (run_dir / "best" / "best_model.zip").read_bytes()
    assert (run_dir / "vecnormalize.pkl").read_bytes() == (run_dir / "best" / "vecnormalize.pkl").read_bytes()
    assert (run_dir / "final" / "model.zip").is_file() and (run_dir / "final" / "vecnormalize.pkl").is_file()
    with np.load(run_dir / "eval" / "evaluations.npz") as e:
        means, steps = e["results"].mean(axis=1), e["timesteps"]
    assert means.size >= 2
    ev = json.loads((run_dir / "eval.json").read_text())
    kept = ev["training"]["kept_checkpoint"]
    assert kept["checkpoint"] == "best" and kept["timesteps"] == int(steps[int(np.argmax(means))])
    assert kept["eval_mean_return"] == pytest.approx(float(means.max()))
    # eval.json's rollout is of the kept policy: its return on the evaluation roads is the best evaluation's
    got = np.mean([row["return"] for row in ev["controllers"]["sb3_ppo"]["per_scenario"].values()])
    assert got == pytest.approx(float(means.max()), rel=1e-4)
    with pytest.raises(ValueError, match="keep_checkpoint = 'last'"):
        load_train_config(ORACLE["ppo"], algo="ppo", overrides={"run.keep_checkpoint": "last"})
    with pytest.raises(ValueError, match="needs evaluations"):
        load_train_config(ORACLE["ppo"], algo="ppo", overrides={"run.keep_checkpoint": "best", "run.eval_freq": 0})


def test_same_seed_trains_the_same_policy(trained, train_script, tmp_path):
    """A second run of the same config and seed gives bitwise the same parameters and statistics
    (what makes the shipped policy reproducible by its command)."""
    algo, config, run_dir = trained
    again = train_script.run(config, tmp_path)
    a, b = load_run(run_dir), load_run(again)
    for (name, pa), (_, pb) in zip(a.model.policy.state_dict().items(), b.model.policy.state_dict().items()):
        assert np.array_equal(pa.numpy(), pb.numpy()), name
    np.testing.assert_array_equal(a.vecnormalize.obs_rms.mean, b.vecnormalize.obs_rms.mean)


def test_evaluate(trained, tmp_path):
    algo, _, run_dir = trained
    evaluate = _script("evaluate")
    result = evaluate.run(run_dir, scenarios=[SCENARIO], controllers=["passive_nominal", "skyhook"], workers=1,
                          out=tmp_path / "evaluation", progress=False)
    name = f"sb3_{algo}"
    assert result.controllers == ("passive_nominal", "skyhook", name)
    m = result.metrics[name][SCENARIO["name"]]
    assert m["wk_rms_mps2"] > 0 and m["tyre_load_rms_rel"] > 0
    assert math.isfinite(result.relative_pct[name][SCENARIO["name"]]["wk_rms_mps2"])
    summary = (tmp_path / "evaluation" / "summary.md").read_text()
    assert f"| {name} |" in summary and "| passive_nominal |" in summary
    # the policy against each law, paired over the roads (one road here: no interval)
    assert "learned policy minus each law" in summary and "| - skyhook |" in summary
    diff = result.front_gains["validation"][name]["aw_gain_minus"]["skyhook"]
    assert diff["mean"] == pytest.approx(result.front_gains["validation"][name]["aw_gain_pts"]["mean"]
                                         - result.front_gains["validation"]["skyhook"]["aw_gain_pts"]["mean"])


def test_evaluate_several_runs_gives_mean_and_std(trained, tmp_path):
    """The same run given twice: two policies with identical metrics, so the std is zero and the
    mean is either run's value; seeds.md holds the table."""
    algo, _, run_dir = trained
    evaluate = _script("evaluate")
    result = evaluate.run([run_dir, run_dir], scenarios=[SCENARIO], controllers=["passive_nominal"], workers=1,
                          out=tmp_path / "seeds", progress=False)
    names = [f"sb3_{algo}_run0", f"sb3_{algo}_run1"]
    assert result.controllers == ("passive_nominal", *names)
    from shockenv.agents.evaluate import seed_statistics

    stats = seed_statistics(result, names)
    single = result.aggregates["validation"][names[0]]["mean_relative_pct"]["wk_rms_mps2"]
    assert stats["wk_rms_mps2"]["mean"] == pytest.approx(single) and stats["wk_rms_mps2"]["std"] == 0.0
    table = (tmp_path / "seeds" / "seeds.md").read_text()
    assert f"{algo}, 2 runs" in table and f"| {names[1]} |" in table and "| passive_nominal |" in table
    # the runs as one family on the front: identical runs give the run's own gain (one road: no interval)
    from shockenv.agents.evaluate import seed_front_gains

    fg = seed_front_gains(result, names, "validation")
    assert fg["aw_gain_pts"]["mean"] == pytest.approx(result.front_gains["validation"][names[0]]["aw_gain_pts"]["mean"])
    assert "a_w gain at equal tyre load vs the passive front" in table
    assert json.loads((tmp_path / "seeds" / "seeds.json").read_text())["runs"] == names


def _zoo_file(tmp_path: Path, body: str) -> Path:
    path = tmp_path / "ppo.yaml"
    path.write_text("MonoShock-v0:\n  n_timesteps: 1000\n  policy: 'MlpPolicy'\n  normalize: true\n" + body)
    return path


def test_unknown_hyperparameter_in_yaml_is_named(tmp_path):
    with pytest.raises(ConfigError, match="learning_rat") as err:
        load_train_config(_zoo_file(tmp_path, "  learning_rat: 0.001\n"), algo="ppo")
    assert "learning_rate" in str(err.value)  # the suggestion
    with pytest.raises(ConfigError, match="buffer_size"):  # a SAC argument is not a PPO one
        load_train_config(_zoo_file(tmp_path, "  buffer_size: 1000\n"), algo="ppo")
    with pytest.raises(ConfigError, match="fidelty"):
        load_train_config(_zoo_file(tmp_path, "  env_kwargs: {fidelty: reduced}\n"), algo="ppo")
    with pytest.raises(ConfigError, match="eval_frq"):
        load_train_config(_zoo_file(tmp_path, "training:\n  eval_frq: 10\n"), algo="ppo")
    with pytest.raises(ConfigError, match="frame_stack"):
        load_train_config(_zoo_file(tmp_path, "  frame_stack: 4\n"), algo="ppo")


def test_overrides_are_strict():
    with pytest.raises(ConfigError, match="n_epoch"):
        load_train_config(algo="ppo", overrides=["n_epoch=3"])
    with pytest.raises(ConfigError, match="hyperparams.gama"):
        load_train_config(algo="sac", overrides=["hyperparams.gama=0.9"])
    cfg = load_train_config(algo="sac", overrides=["gamma=0.98", "env_kwargs.obs_mode=sensors", "run.eval_freq=5"])
    assert cfg.hyperparams["gamma"] == 0.98 and cfg.vecnormalize_kwargs()["gamma"] == 0.98
    assert cfg.env_config().observation.mode == "sensors" and cfg.run.eval_freq == 5


def test_repository_configs_are_rl_zoo_format():
    import yaml

    paths = sorted(p for p in (ROOT / "configs" / "train").glob("*.yaml") if not p.name.startswith("rllib_"))
    assert {p.stem for p in paths} >= {"ppo_sensors", "sac_sensors", "ppo_oracle", "sac_oracle", "ppo_preview"}
    for path in paths:
        cfg = load_train_config(path)  # the algorithm from the file's name
        algo = path.stem.split("_")[0]
        assert isinstance(cfg, TrainConfig) and cfg.algo == algo
        block = yaml.safe_load(path.read_text())["MonoShock-v0"]  # as RL Zoo reads it
        assert block["policy"] == "MlpPolicy" and isinstance(block["n_timesteps"], int)
        floats = [v for k, v in block.items() if k in ("learning_rate", "gamma", "tau", "gae_lambda")]
        # floats, not YAML 1.1 strings such as "3e-4"; RL Zoo's linear schedule "lin_<float>" is a string
        assert all(isinstance(v, float) or (isinstance(v, str) and v.startswith("lin_") and float(v[4:]) > 0)
                   for v in floats), path.name
        assert cfg.model_kwargs()["policy_kwargs"]["net_arch"]


@pytest.mark.parametrize("algo", ["ppo", "sac"])
def test_the_default_recipe_is_the_shipped_policys(algo):
    """``shockenv train --algo <algo>`` takes configs/train/<algo>_sensors.yaml, the recipe of
    agents/policies/<algo>/ on measurable signals; the oracle recipe only when asked for."""
    from shockenv.envs.observation import obs_signals

    default = load_train_config(algo=algo)
    assert default == load_train_config(ROOT / "configs" / "train" / f"{algo}_sensors.yaml", algo=algo)
    assert "oracle" not in obs_signals(default.env_config())
    assert "oracle" in obs_signals(load_train_config(ORACLE[algo]).env_config())


def test_cli_print_config_and_bad_key(train_script, capsys):
    import yaml

    assert train_script.main(["--algo", "sac", "--fidelity", "full", "--set", "gamma=0.98", "--print-config"]) == 0
    printed = yaml.safe_load(capsys.readouterr().out)
    assert printed["MonoShock-v0"]["gamma"] == 0.98 and printed["MonoShock-v0"]["env_kwargs"]["fidelity"] == "full"
    assert train_script.main(["--algo", "ppo", "--set", "env_kwargs.fidelty=full", "--print-config"]) == 2
    assert "fidelty" in capsys.readouterr().err


def test_a_randomised_heavy_cars_tyre_load_is_normalised_by_its_own_static_load():
    """With domain randomisation the training's metrics (scenario_summary, used for eval.json and
    the baselines) are those of the env configured with the drawn car directly: its tyre load
    over its own static load, not the configured car's."""
    from dataclasses import replace

    from shockenv.agents.controllers import Passive
    from shockenv.agents.training import car_static_tyre_force_n, episode_summary, scenario_summary
    from shockenv.envs import MonoShockEnv
    from shockenv.envs.config import RandomisationConfig
    from shockenv.scenario import Scenario

    sc = Scenario(name="heavy", road_class="D", road_seed=4, speed_mps=20.0)
    env = MonoShockEnv(fidelity="reduced", episode_duration_s=0.5, randomisation={"sprung_mass": (1.25, 1.3)})
    got = scenario_summary(env, Passive(), sc)
    own = car_static_tyre_force_n(env)
    configured = env.config.vehicle.static_tyre_force_n
    assert own > 1.1 * configured  # a heavy car was drawn
    _, info = env.reset(seed=sc.seed, options=sc.options)
    assert info["car_static_tyre_force_n"] == own
    direct_cfg = replace(env.config, vehicle=replace(env.config.vehicle, sprung_mass_kg=info["car_sprung_mass_kg"]),
                         randomisation=RandomisationConfig())
    assert direct_cfg.vehicle.static_tyre_force_n == own
    direct = MonoShockEnv(direct_cfg)
    episode = rollout(direct, Passive(), seed=sc.seed, options=sc.options)
    want = episode_summary(episode, own)
    assert got == want
    peak = float(np.max(np.abs(np.asarray(episode.series["tyre_force_n"]) / own - 1.0)))
    assert got["tyre_load_peak_rel"] == pytest.approx(peak, rel=1e-12)
    wrong = episode_summary(episode, configured)["tyre_load_peak_rel"]  # the configured car's load
    assert abs(wrong - got["tyre_load_peak_rel"]) > 0.05


@pytest.mark.parametrize("algo", ["ppo", "sac"])
def test_sensor_configs_use_measurable_signals_and_the_randomised_ranges(algo):
    """configs/train/<algo>_sensors.yaml: sensors only, read as the classic laws read them (exact
    and undelayed: ``agents.base.sensors``), with the velocity estimates a memoryless policy
    needs; the warm start for the algorithm, and exactly the randomisation ranges of
    configs/env/monoshock_randomised.yaml; the warm start from a law without preview or the
    no-preview bound as a privileged teacher; the
    reward of configs/train/ppo_oracle.yaml but for the road-holding weight (chosen per config, e.g. by
    scripts/front_weight.py); the header names the shipped policy it made."""
    import dataclasses

    from shockenv.agents.controllers import make_controller
    from shockenv.envs import make_config
    from shockenv.envs.observation import obs_signals

    path = ROOT / "configs" / "train" / f"{algo}_sensors.yaml"
    assert f"agents/policies/{algo}/" in path.read_text()
    cfg = load_train_config(path, algo=algo)
    env = cfg.env_config()
    assert "oracle" not in obs_signals(env) and env.observation.mode == "sensors"
    ob = env.observation
    assert ob.accel_noise_std_mps2 == ob.height_noise_std_m == 0 and ob.delay_steps == 0
    assert ob.sensor_estimates and ob.sensor_speed
    assert env.randomisation == make_config(ROOT / "configs" / "env" / "monoshock_randomised.yaml").randomisation
    assert env.randomisation.enabled
    # the warm start: a law without preview, or the no-preview bound as a privileged teacher (it
    # drives the demonstrations; the policy is fitted from its own observation, checked above)
    teacher = make_controller(cfg.run.warm_start_controller)
    assert set(teacher.signals) <= {"accelerometers", "ride_height"} or teacher.name == "oracle"
    full_state = load_train_config(ORACLE["ppo"]).env_config()  # the first PPO recipe's reward and roads
    assert env.reward == dataclasses.replace(full_state.reward, road_holding=env.reward.road_holding)
    assert env.road == full_state.road


def test_preview_config_trains_and_evaluates_on_its_own_observation(train_script, tmp_path):
    """configs/train/ppo_preview.yaml, shrunk: the warm start from the privileged teacher
    oracle_preview (true state and road ahead) runs on the training env's observation (sensors,
    estimates, preview: no oracle row), and the evaluations during training see the same rows as
    the policy (a layout mismatch fails in VecNormalize)."""
    from shockenv.envs.observation import obs_signals

    path = ROOT / "configs" / "train" / "ppo_preview.yaml"
    config = load_train_config(path, algo="ppo", overrides={
        **TINY, **TINY_ALGO["ppo"], "run.warm_start_episodes": 2, "run.warm_start_epochs": 1, "run.eval_freq": 256},
        seed=1, n_envs=2, total_timesteps=512)
    env = config.env_config()
    assert env.observation.sensor_estimates and env.observation.preview_distances_m
    assert config.run.warm_start_controller == "oracle_preview"
    assert obs_signals(env) == ("accelerometers", "ride_height", "preview")  # the teacher's inputs stay its own
    run_dir = train_script.run(config, tmp_path, progress_bar=False)
    ev = json.loads((run_dir / "eval.json").read_text())
    assert ev["training"]["timesteps"] >= 512
    assert math.isfinite(ev["controllers"]["sb3_ppo"]["mean"]["wk_rms_mps2"])
