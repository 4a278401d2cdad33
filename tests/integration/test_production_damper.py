"""The production passenger-car set (configs/damper/production_suv_front.yaml): it matches its
data-sheet table, and the env driving it keeps its rebound/compression asymmetry at every action."""

from __future__ import annotations

import numpy as np
import pytest

from shockenv.config import load_config
from shockenv.damper.characteristic import steady_force
from shockenv.damper.params import DamperParams
from shockenv.envs import MonoShockEnv, make_config
from shockenv.envs import kernel as kn
from shockenv.envs.config import ActionConfig, EnvConfig
from shockenv.envs.core import command_map
from shockenv.resources import config_file

# large-SUV front damper, tabulated steady curve (docs/references.md; STANDARDS.md, production dampers)
SPEEDS_MPS = np.array([0.132, 0.528, 1.056])
REBOUND_N = np.array([902.0, 2178.0, 4054.0])
COMPRESSION_N = np.array([-557.0, -744.0, -971.0])


@pytest.fixture(scope="module")
def damper() -> DamperParams:
    return load_config(DamperParams, config_file("damper", "production_suv_front"))


def test_the_set_matches_its_table_within_10_percent(damper):
    reb = steady_force(damper, SPEEDS_MPS, include_gas=False)
    com = steady_force(damper, -SPEEDS_MPS, include_gas=False)
    assert np.all(np.abs(reb / REBOUND_N - 1.0) < 0.10), reb
    assert np.all(np.abs(com / COMPRESSION_N - 1.0) < 0.10), com
    assert damper.rebound_valve != damper.compression_valve


def _ratios(config: EnvConfig, speed_mps: float) -> list[float]:
    """Rebound / |compression| damping force at soft, mid and firm (shared channel, both kinds)."""
    cmd_map = command_map(config)
    out = []
    for c in (0.0, 0.5, 1.0):
        u = np.zeros(4)
        kn._command(np.full(config.action.size, c), cmd_map, u)
        reb = steady_force(config.damper, speed_mps, command=u, include_gas=False)[0]
        com = steady_force(config.damper, -speed_mps, command=u, include_gas=False)[0]
        out.append(reb / -com)
    return out


def test_env_keeps_the_asymmetry_across_the_action_range(damper):
    cfg = make_config(damper="production_suv_front", vehicle="suv_front_corner")
    assert cfg.resolved_action_ranges == "relative"  # auto: the valves differ
    nominal_ratio = steady_force(damper, 0.528, include_gas=False)[0] / -steady_force(damper, -0.528,
                                                                                        include_gas=False)[0]
    assert nominal_ratio > 2.5
    # rebound stays firmer than compression at soft, mid and firm, at low and high speed
    for speed in (0.132, 0.528, 1.056):
        ratios = _ratios(cfg, speed)
        assert all(r > 1.2 for r in ratios), (speed, ratios)
    # the soft..firm sweep moves both directions
    cmd = command_map(cfg)
    assert np.all(cmd[:2, kn.M_HI] > cmd[:2, kn.M_LO]) and np.all(cmd[2:, kn.M_HI] < cmd[2:, kn.M_LO])


def test_the_nominal_action_is_the_data_sheet_damper(damper):
    """At reset the actuators sit at the damper's own setting: in relative ranges that command is
    the set's own per-direction valving (the table); absolute ranges force one blow-off pressure
    and one bleed area on both directions."""
    for ranges, own in (("auto", True), ("absolute", False)):
        env = MonoShockEnv(damper="production_suv_front", vehicle="suv_front_corner", fidelity="reduced",
                           episode_duration_s=0.05, overrides=[f"action.ranges={ranges}"])
        env.reset(seed=0)
        u = np.zeros(4)
        kn._command(env.core.cs[0], env.core.cmd_map, u)
        nominal = np.array([damper.rebound_valve.blow_off_pressure_pa, damper.compression_valve.blow_off_pressure_pa,
                            damper.rebound_valve.bleed_area_m2, damper.compression_valve.bleed_area_m2])
        assert np.allclose(u, nominal, rtol=1e-9) == own, (ranges, u, nominal)
        if not own:
            assert u[0] == u[1] and u[2] == u[3]
        env.close()


def test_relative_ranges_of_the_thesis_set_are_the_absolute_ones_scaled():
    thesis = EnvConfig()
    assert thesis.resolved_action_ranges == "absolute"
    rel = EnvConfig(action=ActionConfig(ranges="relative", blow_off_scale_range=(0.1, 2.0)))
    m_abs, m_rel = command_map(thesis), command_map(rel)
    assert np.allclose(m_rel[:2], m_abs[:2])  # 0.1 and 2 x 0.2 MPa
    assert np.allclose(m_rel[2:, kn.M_LO], 5.0 * m_abs[2:, kn.M_FIXED])


def test_bad_relative_ranges_are_named():
    with pytest.raises(ValueError, match="bleed_scale_range"):
        ActionConfig(bleed_scale_range=(0.5, 5.0))
    with pytest.raises(ValueError, match="ranges"):
        ActionConfig(ranges="per_direction")
    with pytest.raises(ValueError, match="bleed_scale_range"):
        EnvConfig(action=ActionConfig(ranges="relative", bleed_scale_range=(2000.0, 0.5)))


@pytest.mark.parametrize("fidelity", ["reduced", "full"])
def test_env_runs_with_the_production_car_and_damper(fidelity):
    env = MonoShockEnv(damper="production_suv_front", vehicle="suv_front_corner", fidelity=fidelity,
                       episode_duration_s=0.5)
    obs, _ = env.reset(seed=3)
    total = 0.0
    for k in range(env.config.max_episode_steps):
        obs, reward, terminated, truncated, info = env.step(np.full(env.action_space.shape, [-1.0, 0.0, 1.0][k % 3]))
        total += reward
        assert np.all(np.isfinite(obs))
    assert truncated and np.isfinite(total)
    env.close()
