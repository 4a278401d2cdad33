"""Tests of shockenv.envs.render: frame shape, what changes the pixels, determinism, validation."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from shockenv.envs.render import FrameData, Renderer, render_frame

W, H = 320, 240  # the shared renderer's size (small: fast)


def make_snap(**changes: object) -> FrameData:
    x = np.linspace(-2.0, 4.0, 121)
    z = 0.02 * np.sin(2 * np.pi * x / 1.7) + 0.006 * np.sin(2 * np.pi * x / 0.45)
    fields = dict(
        time_s=1.25, speed_mps=20.0, road_x_m=x, road_z_m=z, z_road_m=float(np.interp(0.0, x, z)),
        z_sprung_m=0.004, z_unsprung_m=0.002, stroke_m=0.002, stroke_limits_m=(-0.07, 0.08),
        p_rod_pa=2.4e6, p_head_pa=1.9e6, p_gas_pa=2.0e6, p_vapour_pa=0.0,
        cavitating_rod=False, cavitating_head=False, valve_command=(0.3, 0.8),
        valve_labels=("blow-off", "bleed"), blowoff_open_rebound=False, blowoff_open_compression=False,
        tyre_force_n=3100.0, static_tyre_force_n=3286.0, damper_force_n=-250.0, sprung_acc_mps2=0.8,
        lift_off=False, bump_stop=False)
    fields.update(changes)
    return FrameData(**fields)


@pytest.fixture(scope="module")
def renderer():
    r = Renderer(W, H)
    yield r
    r.close()


def n_changed(a: np.ndarray, b: np.ndarray) -> int:
    return int(np.count_nonzero(np.any(a != b, axis=-1)))


# --- output ------------------------------------------------------------------------------------


@pytest.mark.parametrize("size", [(640, 480), (200, 150)])
def test_shape_dtype(size: tuple[int, int]) -> None:
    w, h = size
    frame = render_frame(make_snap(), w, h)
    assert frame.shape == (h, w, 3)
    assert frame.dtype == np.uint8
    assert frame.flags.c_contiguous
    # a real picture, not a blank canvas
    assert len(np.unique(frame.reshape(-1, 3), axis=0)) > 50


def test_odd_sizes_exact() -> None:
    for w, h in ((64, 64), (291, 203), (641, 479)):
        assert render_frame(make_snap(), w, h).shape == (h, w, 3)


def test_frame_is_a_copy(renderer: Renderer) -> None:
    a = renderer.draw(make_snap())
    a_saved = a.copy()
    renderer.draw(make_snap(stroke_m=0.05))
    np.testing.assert_array_equal(a, a_saved)


# --- what changes the picture ------------------------------------------------------------------


def test_stroke_changes_frame(renderer: Renderer) -> None:
    base = renderer.draw(make_snap())
    moved = renderer.draw(make_snap(stroke_m=0.04))
    assert n_changed(base, moved) > 200


def test_pressure_changes_frame_locally(renderer: Renderer) -> None:
    base = renderer.draw(make_snap())
    for field in ("p_rod_pa", "p_head_pa", "p_gas_pa"):
        changed = renderer.draw(make_snap(**{field: 3.6e6}))
        n = n_changed(base, changed)
        # the chamber colour and its label change; the layout does not
        assert 20 < n < 0.1 * W * H, (field, n)


def test_cavitation_marked(renderer: Renderer) -> None:
    low = dict(p_rod_pa=0.0)
    plain = renderer.draw(make_snap(**low))
    cav = renderer.draw(make_snap(cavitating_rod=True, **low))
    assert n_changed(plain, cav) > 50
    cav_head = renderer.draw(make_snap(cavitating_head=True, p_head_pa=0.0))
    assert n_changed(renderer.draw(make_snap(p_head_pa=0.0)), cav_head) > 50


def test_lift_off_draws_differently(renderer: Renderer) -> None:
    contact = renderer.draw(make_snap())
    lifted = renderer.draw(make_snap(lift_off=True, tyre_force_n=0.0))
    assert n_changed(contact, lifted) > 300
    # the wheel is raised: the tyre's dark pixels reach less far down in the wheel's column
    col = slice(int(0.25 * W), int(0.35 * W))

    def lowest_tyre_row(frame: np.ndarray) -> int:
        dark = np.all(frame[:, col] < 45, axis=-1).any(axis=1)  # tyre, not the road edge
        return int(np.nonzero(dark)[0].max())

    assert lowest_tyre_row(lifted) < lowest_tyre_row(contact)


def test_warnings_and_valves_change_frame(renderer: Renderer) -> None:
    base = renderer.draw(make_snap())
    assert n_changed(base, renderer.draw(make_snap(bump_stop=True))) > 50
    assert n_changed(base, renderer.draw(make_snap(blowoff_open_rebound=True))) > 5
    assert n_changed(base, renderer.draw(make_snap(valve_command=(0.9, 0.8)))) > 50


# --- determinism and reuse ---------------------------------------------------------------------


def test_reuse_is_deterministic(renderer: Renderer) -> None:
    a = make_snap()
    first = renderer.draw(a)
    for other in (make_snap(stroke_m=-0.06, lift_off=True, cavitating_head=True),
                  make_snap(road_z_m=np.zeros(121), bump_stop=True)):
        renderer.draw(other)
    again = renderer.draw(a)
    np.testing.assert_array_equal(first, again)
    # a fresh renderer draws the same pixels as a reused one
    np.testing.assert_array_equal(first, render_frame(a, W, H))


def test_valve_labels_can_change(renderer: Renderer) -> None:
    a = make_snap()
    first = renderer.draw(a)
    one = renderer.draw(make_snap(valve_command=(0.5,), valve_labels=("current",)))
    none = renderer.draw(make_snap(valve_command=(), valve_labels=()))
    assert one.shape == none.shape == (H, W, 3)
    assert n_changed(one, none) > 20
    np.testing.assert_array_equal(first, renderer.draw(a))


def test_closed_renderer() -> None:
    with Renderer(64, 64) as r:
        r.draw(make_snap())
    with pytest.raises(RuntimeError, match="closed"):
        r.draw(make_snap())
    r.close()  # idempotent


# --- validation --------------------------------------------------------------------------------


@pytest.mark.parametrize("bad", [63, 0, -640, 640.0, True, "640", None])
def test_bad_width_raises(bad: object) -> None:
    with pytest.raises(ValueError, match="width"):
        Renderer(bad, 480)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="width"):
        render_frame(make_snap(), width=bad)  # type: ignore[arg-type]


def test_bad_height_raises() -> None:
    with pytest.raises(ValueError, match="height"):
        render_frame(make_snap(), 640, 10)
    with pytest.raises(ValueError, match="vertical_scale"):
        Renderer(64, 64, vertical_scale=0.0)


@pytest.mark.parametrize("field", ["time_s", "stroke_m", "p_rod_pa", "tyre_force_n", "sprung_acc_mps2",
                                   "z_sprung_m", "p_vapour_pa"])
@pytest.mark.parametrize("value", [math.nan, math.inf])
def test_non_finite_scalar_names_field(field: str, value: float) -> None:
    with pytest.raises(ValueError, match=field):
        make_snap(**{field: value})


def test_non_finite_arrays_and_tuples_name_field() -> None:
    z = np.zeros(121)
    z[7] = np.nan
    with pytest.raises(ValueError, match="road_z_m"):
        make_snap(road_z_m=z)
    with pytest.raises(ValueError, match="road_x_m"):
        make_snap(road_x_m=np.r_[np.linspace(-2, 4, 120), np.inf])
    with pytest.raises(ValueError, match="stroke_limits_m"):
        make_snap(stroke_limits_m=(-0.07, math.nan))
    with pytest.raises(ValueError, match="valve_command"):
        make_snap(valve_command=(math.nan, 0.5))


def test_other_bad_frame_data() -> None:
    with pytest.raises(ValueError, match="valve_command"):
        make_snap(valve_command=(1.5, 0.5))
    with pytest.raises(ValueError, match="valve_labels"):
        make_snap(valve_labels=("blow-off",))
    with pytest.raises(ValueError, match="road_x_m"):
        make_snap(road_z_m=np.zeros(50))
    with pytest.raises(ValueError, match="road_x_m"):
        make_snap(road_x_m=np.linspace(4, -2, 121))
    with pytest.raises(ValueError, match="stroke_limits_m"):
        make_snap(stroke_limits_m=(0.08, -0.07))
    with pytest.raises(ValueError, match="static_tyre_force_n"):
        make_snap(static_tyre_force_n=0.0)
    with pytest.raises(TypeError, match="lift_off"):
        make_snap(lift_off="yes")
    with pytest.raises(TypeError, match="snap"):
        render_frame({"time_s": 0.0}, 64, 64)  # type: ignore[arg-type]


def test_frame_data_is_a_frozen_copy() -> None:
    x = np.linspace(-2.0, 4.0, 121)
    z = np.zeros_like(x)
    snap = make_snap(road_x_m=x, road_z_m=z, valve_labels=["blow-off", "bleed"])
    z[0] = 1.0
    assert snap.road_z_m[0] == 0.0
    assert not snap.road_z_m.flags.writeable
    assert snap.valve_labels == ("blow-off", "bleed")
    assert snap.p_vapour_pa == 0.0
    with pytest.raises(dataclasses.FrozenInstanceError):
        snap.stroke_m = 0.0  # type: ignore[misc]
    moved = dataclasses.replace(snap, stroke_m=0.01)
    assert moved.stroke_m == 0.01 and moved.valve_command == snap.valve_command
