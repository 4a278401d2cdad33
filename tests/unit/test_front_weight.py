"""scripts/front_weight.py: the road-holding weight whose reward lines run along the passive front."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

ROOT = Path(__file__).resolve().parents[2]
_spec = importlib.util.spec_from_file_location("_shockenv_script_front_weight", ROOT / "scripts" / "front_weight.py")
front_weight = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(front_weight)


def _results(front_tyre, front_aw, points):
    return {"report_split": "validation",
            "passive_front": {"validation": {"front_aw_pct": list(front_aw), "front_tyre_pct": list(front_tyre)}},
            "front_gains": {"validation": {k: {"aw_pct": {"mean": a}, "tyre_pct": {"mean": t}}
                                           for k, (a, t) in points.items()}}}


@settings(max_examples=50, deadline=None)
@given(slope=st.floats(0.1, 10.0), aw=st.floats(50.0, 95.0), tyre=st.floats(102.0, 128.0))
def test_weight_makes_the_reward_level_along_a_straight_front(slope, aw, tyre):
    """On a straight front a = c - s T the weight is s a / T, and the linearised reward change
    -2 (a da + w T dT) of a step along the front (da = -s dT) is then zero."""
    t = np.linspace(100.0, 130.0, 7)[::-1]  # soft end first, as the benchmark lists it
    a = 100.0 - slope * (t - 100.0)
    (row,) = front_weight.aligned_weights(_results(t, a, {"law": (aw, tyre)}), window=2.0)
    assert row["inside_front"]
    assert row["slope_aw_per_tyre"] == pytest.approx(-slope, rel=1e-9)
    w = row["road_holding_weight"]
    assert w == pytest.approx(slope * aw / tyre, rel=1e-9)
    d_tyre = 1e-3
    d_aw = row["slope_aw_per_tyre"] * d_tyre  # a step along the front
    assert -2.0 * (aw * d_aw + w * tyre * d_tyre) == pytest.approx(0.0, abs=1e-9)


def test_secant_over_the_window_and_points_beyond_the_front():
    """A kinked front: the secant spans the window on both sides (clipped at the front's end);
    a point at lower tyre load than the front's end has no slope; an unknown name is refused."""
    t = np.array([130.0, 110.0, 100.0])
    a = np.array([60.0, 70.0, 90.0])  # slope -0.5 above 110, -2 below
    rows = front_weight.aligned_weights(_results(t, a, {"kink": (65.0, 110.0), "end": (80.0, 101.0),
                                                        "beyond": (80.0, 98.0)}), window=4.0)
    kink, end, beyond = rows
    assert kink["slope_aw_per_tyre"] == pytest.approx((68.0 - 78.0) / 8.0)  # a(114) = 68, a(106) = 78
    assert end["slope_aw_per_tyre"] == pytest.approx((80.0 - 90.0) / 5.0)   # window clipped to [100, 105]
    assert not beyond["inside_front"] and beyond["road_holding_weight"] is None
    with pytest.raises(KeyError, match="'nobody'"):
        front_weight.aligned_weights(_results(t, a, {}), ["nobody"])
