"""The signals contract (agents/base.py): a controller reads only what it declares."""

from __future__ import annotations

import numpy as np
import pytest

from shockenv.agents.base import SIGNALS, SignalError, declared_signals, rollout, signal_class
from shockenv.envs import MonoShockEnv, make_config
from shockenv.envs.observation import obs_signals

OPTS = {"road_class": "C", "road_seed": 30700, "speed_mps": 20.0}


@pytest.fixture(scope="module")
def env():
    e = MonoShockEnv(fidelity="reduced", episode_duration_s=0.2)
    yield e
    e.close()


class _Probe:
    """Reads what ``read`` says in act (info key, 'obs', 'sensors:<key>') or in reset ('env:<attr>')."""

    name = "probe"

    def __init__(self, signals, read: str) -> None:
        self.signals, self.read = signals, read

    def reset(self, env, dt_s):
        self._n = env.action_space.shape[0]
        if self.read.startswith("env:"):
            getattr(env, self.read[4:])

    def act(self, obs, info):
        if self.read == "obs":
            np.asarray(obs)
        elif self.read.startswith("sensors:"):
            info["sensors"][self.read[8:]]
        elif self.read.startswith("get:"):
            info.get(self.read[4:])
        elif not self.read.startswith("env:"):
            info[self.read]
        return np.zeros(self._n, dtype=np.float32)


@pytest.mark.parametrize("signals, read", [
    (("accelerometers",), "travel_m"),             # ride height not declared
    (("accelerometers",), "sensors:ride_height_m"),
    (("accelerometers", "ride_height"), "tyre_force_n"),  # a true state: oracle only
    (("accelerometers", "ride_height"), "get:road_height_m"),  # .get does not hide it
    ((), "acc_sprung_mps2"),
    (("accelerometers", "ride_height"), "obs"),    # the full observation carries true velocities
    (("accelerometers", "ride_height"), "env:core"),  # the env's state in reset
])
def test_an_undeclared_read_is_rejected(env, signals, read) -> None:
    with pytest.raises(SignalError, match="did not declare|oracle"):
        rollout(env, _Probe(signals, read), seed=0, options=OPTS, max_steps=3)


@pytest.mark.parametrize("signals, read", [
    (("accelerometers",), "acc_sprung_mps2"),
    (("accelerometers", "ride_height"), "sensors:ride_height_m"),
    (("pressures",), "p_rod_pa"),
    (("valve_position",), "valve_position"),
    ((), "time_s"),
    (("oracle",), "tyre_force_n"),
    (("oracle",), "obs"),
    (("oracle",), "env:core"),
])
def test_a_declared_read_is_allowed(env, signals, read) -> None:
    rollout(env, _Probe(signals, read), seed=0, options=OPTS, max_steps=3)


def test_a_controller_must_declare(env) -> None:
    class Silent:
        name = "silent"

        def reset(self, env, dt_s):
            pass

        def act(self, obs, info):
            return np.zeros(2, dtype=np.float32)

    with pytest.raises(SignalError, match="declares no signals"):
        rollout(env, Silent(), seed=0, options=OPTS, max_steps=2)
    with pytest.raises(SignalError, match="unknown"):
        declared_signals(_Probe(("gps",), "time_s"))
    with pytest.raises(SignalError, match="tuple"):
        declared_signals(_Probe("oracle", "time_s"))


def test_the_sensor_observation_holds_the_measurable_set() -> None:
    assert obs_signals(make_config()) == ("oracle",)
    assert obs_signals(make_config(obs_mode="sensors")) == ("accelerometers", "ride_height")
    cfg = make_config(obs_mode="sensors", overrides=["observation.sensor_pressures=true",
                                                     "observation.preview_distances_m=[2.0, 4.0]"])
    assert obs_signals(cfg) == ("accelerometers", "ride_height", "pressures", "preview")
    assert set(obs_signals(cfg)) <= set(SIGNALS) - {"oracle"}
    # a sensors-mode observation is open to a controller that declares its signals
    env = MonoShockEnv(config=make_config(obs_mode="sensors", fidelity="reduced", episode_duration_s=0.2))
    rollout(env, _Probe(("accelerometers", "ride_height"), "obs"), seed=0, options=OPTS, max_steps=3)
    with pytest.raises(SignalError, match="observation"):
        rollout(env, _Probe(("accelerometers",), "obs"), seed=0, options=OPTS, max_steps=3)


def test_shipped_controllers_declare_and_label() -> None:
    from shockenv.agents.benchmark import resolve_controllers
    from shockenv.agents.benchmark.lineup import controller_signals

    lineup = resolve_controllers(None)
    classes = {c: controller_signals(v)["signal_class"] for c, v in lineup.items()}
    assert classes["passive_nominal"] == "none" and classes["skyhook"] == "accelerometers+ride_height"
    assert signal_class(("oracle", "accelerometers")) == "oracle"
