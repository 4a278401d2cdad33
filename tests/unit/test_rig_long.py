"""``run_rig`` accepts any duration (issue 11): long fast runs are solved in segments, each on its
own time axis, and ``record_every`` keeps the record coarse."""

from __future__ import annotations

import numpy as np
import pytest

from shockenv import rig
from shockenv.damper import Damper
from shockenv.damper.params import DamperParams


@pytest.fixture(scope="module")
def reduced() -> Damper:
    return Damper(DamperParams(), "reduced")


def test_segmented_run_continues_the_unsegmented_one(reduced, monkeypatch):
    stroke = rig.SineStroke(5.0, peak_velocity_mps=0.3, cycles=10)
    whole = rig.run_rig(reduced, stroke, dt_s=2e-4)
    monkeypatch.setattr(rig, "SEGMENT_STEPS", 1000)  # 10 segments
    split = rig.run_rig(reduced, stroke, dt_s=2e-4)
    coarse = rig.run_rig(reduced, stroke, dt_s=2e-4, record_every=7)
    # the error control restarts its step size at each segment: equal within its tolerance
    force = whole.column("force_rig")
    tol = 1e-3 * np.abs(force).max()
    assert split.t_s.shape == whole.t_s.shape and np.array_equal(split.t_s, whole.t_s)
    assert np.abs(split.column("force_rig") - force).max() <= tol
    assert np.array_equal(coarse.t_s, whole.t_s[::7])
    assert np.abs(coarse.column("force_rig") - force[::7]).max() <= tol
    assert np.array_equal(coarse.inputs, whole.inputs[::7])


def test_bad_record_every_is_named(reduced):
    with pytest.raises(ValueError, match="record_every"):
        rig.run_rig(reduced, rig.SineStroke(5.0, peak_velocity_mps=0.1), record_every=0)


@pytest.mark.slow
def test_a_run_longer_than_one_uniform_time_axis_holds(reduced, monkeypatch):
    """3000 s at 5e-4 s: 6e6 grid intervals, beyond what one absolute time axis keeps uniform to
    1e-9 (the "non-uniform time grid" refusal of long runs); reduced fidelity, one record a
    second. Its first 300 s (a segment boundary at 250 s) match a run in one piece."""
    stroke = rig.SineStroke(0.25, peak_velocity_mps=0.1, cycles=750)
    result = rig.run_rig(reduced, stroke, dt_s=5e-4, record_every=2000)
    assert result.t_s[-1] == pytest.approx(3000.0) and result.states.shape == (3001, reduced.n_states)
    assert np.isfinite(result.states).all() and np.isfinite(result.column("force_rig")).all()
    monkeypatch.setattr(rig, "SEGMENT_STEPS", 10**7)
    first = rig.run_rig(reduced, rig.SineStroke(0.25, peak_velocity_mps=0.1, cycles=75), dt_s=5e-4,
                        record_every=2000)
    force = first.column("force_rig")
    assert np.array_equal(first.t_s, result.t_s[:301])
    assert np.abs(result.column("force_rig")[:301] - force).max() <= 1e-3 * np.abs(force).max()
