"""The ``render_mode="rgb_array"`` frame of the quarter-car environment (no Gymnasium here).

A side view of one corner: the road profile scrolls under a fixed wheel (wheel contact at road
``x = 0``, driving towards ``+x``, i.e. to the right), the tyre, the unsprung block, the coil
spring and, beside it, a cut-away monotube damper whose chambers are coloured by pressure, then a
panel of numbers. :func:`render_frame` draws one frame; :class:`Renderer` keeps one Agg figure
and redraws only the moving artists over a cached background, for the env's ``render()``.

Sign conventions follow ``docs/model.md`` and :mod:`shockenv.damper`: the stroke ``x`` is
the piston (rod) displacement relative to the tube, positive in extension (rebound); the tube is
on the unsprung mass and the rod on the sprung mass; pressures are absolute in Pa; the damper
force is the force on the sprung mass, positive upward; vertical positions are relative to static
equilibrium, positive upward.

Drawing scale. Vertical *motions* (road heights, mass positions, stroke) are drawn
``vertical_scale`` times larger than life (3x by default, stated in the bottom-left corner);
the parts themselves are schematic. The damper is kept internally consistent in that scale: the
tube stands on the unsprung block and the rod (fixed drawn length) carries the sprung block, so
the piston moves ``vertical_scale * stroke`` in the tube and the sprung block with it, the
piston meets the two bump-stop marks exactly at ``stroke_limits_m``, and the floating piston
moves by the rod-to-bore area ratio times the piston travel (the oil volume the rod displaces).
The dead lengths of the chambers beyond the travel are schematic, not the real volumes.
The wheel centre follows ``z_unsprung_m`` (the tyre, sunk into the road by its scaled static
deflection, is lifted clear of it when ``lift_off`` is set); the sprung block rides on the rod,
and a dashed "static" line marks where its top sits at ``z_sprung_m = 0``, so body heave reads
against it. Chamber colours use one fixed scale, :data:`PRESSURE_RANGE_PA` (0-4 MPa, viridis).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import Any

import numpy as np

from .._checks import finite

__all__ = ["FrameData", "Renderer", "render_frame", "PRESSURE_RANGE_PA", "MIN_SIZE_PX"]

#: fixed pressure colour scale (absolute pressure, Pa) and its colormap
PRESSURE_RANGE_PA = (0.0, 4.0e6)
_PRESSURE_CMAP = "viridis"
#: smallest accepted frame side, pixels
MIN_SIZE_PX = 64

# --- damper proportions (default parameter set ``thesis_monotube``) ----------------------------
# Only the drawn rod width and the floating-piston travel use them (see the module docstring).
_BORE_M = 0.036
_ROD_M = 0.0115
_ROD_TO_BORE = _ROD_M / _BORE_M  # diameter ratio: drawn rod width / bore
_AREA_RATIO = _ROD_TO_BORE**2  # floating-piston travel / piston travel
#: static tyre deflection of a typical corner (~335 kg on 180 kN/m), drawn as the tyre's squash
_STATIC_TYRE_DEFLECTION_M = 0.018

# --- schematic sizes, in scene units (the vertical unit of the scene; 1 = one drawn metre) -----
_R_TYRE, _R_RIM, _R_HUB = 0.30, 0.19, 0.055
_LIFT_GAP_MIN = 0.08  # the smallest drawn tyre-road gap when lift_off is set
_U_W, _U_H, _U_CLEAR = 0.80, 0.13, 0.04  # unsprung block: width, height, clearance over the tyre
_S_W, _S_H = 1.30, 0.34  # sprung block
_X_SPRING, _X_DAMPER = -0.25, 0.19  # spring and damper axes relative to the wheel centre
_SPRING_W, _SPRING_COILS, _SPRING_END = 0.17, 7, 0.035
_T_W, _WALL = 0.31, 0.015  # damper tube outer width, wall
_EYE = 0.035  # tube bottom above the unsprung block
_H_GAS0, _H_FP, _H_HEAD_MIN = 0.11, 0.028, 0.05  # gas at mid-stroke, floating piston, head dead
_H_PISTON, _H_ROD_MIN, _H_CAP = 0.04, 0.045, 0.022
_ROD_CLEAR = 0.06  # sprung block over the tube top at full compression
_Y_BOTTOM = -0.62  # bottom edge of the view
_WHEEL_AT = 0.30  # the wheel's horizontal position, fraction of the frame width

# --- colours -----------------------------------------------------------------------------------
_SKY_TOP, _SKY_BOTTOM = (0.80, 0.88, 0.95), (0.96, 0.97, 0.98)
_GROUND, _GROUND_EDGE = "#8a7f72", "#3b3631"
_TYRE, _RIM, _HUB = "#262626", "#b9bec4", "#4a4f55"
_UNSPRUNG, _SPRUNG, _BLOCK_EDGE = "#6b7680", "#36587c", "#1d2b3a"
_STEEL, _STEEL_DARK, _ROD = "#9aa1a9", "#4b5158", "#d0d4d9"
_SPRING = "#b5462f"
_VALVE_SHUT, _VALVE_OPEN = "#8c8c8c", "#ff8c1a"
_WARN_ON, _WARN_OFF = "#d62728", "#c8c8c8"
_BAR_SOFT, _BAR_FIRM = np.array([0.36, 0.68, 0.89]), np.array([0.75, 0.22, 0.17])
_MONO = "DejaVu Sans Mono"
_PANEL_PX = 356.0  # panel height in pixels of a 480-px-high frame (it scales with the frame)


def _py(px: float) -> float:
    """Panel y coordinate (0 bottom, 1 top) of a point ``px`` pixels below the panel's top."""
    return 1.0 - px / _PANEL_PX


# ----------------------------------------------------------------------------------------------
# Frame data
# ----------------------------------------------------------------------------------------------


def _flag(name: str, value: Any) -> bool:
    if not isinstance(value, (bool, np.bool_)):
        raise TypeError(f"FrameData.{name} must be a bool, got {value!r}")
    return bool(value)


def _profile(name: str, value: Any) -> np.ndarray:
    try:
        a = np.array(value, dtype=np.float64)  # a copy: the snapshot does not alias env state
    except (TypeError, ValueError) as exc:
        raise TypeError(f"FrameData.{name} must be a 1-D array of numbers") from exc
    if a.ndim != 1 or a.size < 2:
        raise ValueError(f"FrameData.{name} must be 1-D with >= 2 points, got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"FrameData.{name} must be finite, got non-finite values")
    a.setflags(write=False)
    return a


_BOOL_FIELDS = frozenset({"cavitating_rod", "cavitating_head", "blowoff_open_rebound",
                          "blowoff_open_compression", "lift_off", "bump_stop"})


@dataclass(frozen=True, eq=False, kw_only=True)
class FrameData:
    """Everything one frame shows, in SI units (keyword-only; validated on construction).

    Positions are relative to static equilibrium, positive up; ``stroke_m`` is the damper stroke
    ``x`` (positive = extension) and ``stroke_limits_m`` its (compression, extension) bump-stop
    positions in the same coordinate; pressures are absolute; ``damper_force_n`` acts on the
    sprung mass, positive up. ``road_x_m`` is increasing and relative to the tyre contact point
    (the car drives towards ``+x``). ``valve_command`` holds one value in [0, 1] (0 = soft,
    1 = firm) per actuated channel, named by ``valve_labels``.

    Raises ``ValueError`` naming the field for non-finite or out-of-range numbers and
    ``TypeError`` for values of the wrong kind. Arrays are copied and made read-only.
    """

    time_s: float
    speed_mps: float
    road_x_m: np.ndarray
    road_z_m: np.ndarray
    z_road_m: float
    z_sprung_m: float
    z_unsprung_m: float
    stroke_m: float
    stroke_limits_m: tuple[float, float]
    p_rod_pa: float
    p_head_pa: float
    p_gas_pa: float
    p_vapour_pa: float = 0.0
    cavitating_rod: bool
    cavitating_head: bool
    valve_command: tuple[float, ...]
    valve_labels: tuple[str, ...]
    blowoff_open_rebound: bool
    blowoff_open_compression: bool
    tyre_force_n: float
    static_tyre_force_n: float
    damper_force_n: float
    sprung_acc_mps2: float
    lift_off: bool
    bump_stop: bool

    def __post_init__(self) -> None:
        def put(name: str, value: Any) -> None:
            object.__setattr__(self, name, value)

        for f in fields(self):
            name, value = f.name, getattr(self, f.name)
            if name in ("road_x_m", "road_z_m"):
                put(name, _profile(name, value))
            elif name == "stroke_limits_m":
                lim = tuple(value)
                if len(lim) != 2:
                    raise ValueError(f"FrameData.{name} must be (compression, extension), got {value!r}")
                lo, hi = (finite(f"FrameData.{name}", v) for v in lim)
                if not lo < hi:
                    raise ValueError(f"FrameData.{name} must have compression < extension, got {value!r}")
                put(name, (lo, hi))
            elif name == "valve_command":
                cmd = tuple(finite(f"FrameData.{name}", v) for v in value)
                if any(not 0.0 <= c <= 1.0 for c in cmd):
                    raise ValueError(f"FrameData.{name} values must lie in [0, 1], got {cmd!r}")
                put(name, cmd)
            elif name == "valve_labels":
                labels = (value,) if isinstance(value, str) else tuple(value)
                if not all(isinstance(s, str) for s in labels):
                    raise TypeError(f"FrameData.{name} must be strings, got {value!r}")
                put(name, labels)
            elif name in _BOOL_FIELDS:
                put(name, _flag(name, value))
            else:
                put(name, finite(f"FrameData.{name}", value))
        if self.road_x_m.shape != self.road_z_m.shape:
            raise ValueError(f"FrameData.road_x_m and road_z_m differ in length: "
                             f"{self.road_x_m.size} vs {self.road_z_m.size}")
        if np.any(np.diff(self.road_x_m) <= 0.0):
            raise ValueError("FrameData.road_x_m must be strictly increasing")
        if len(self.valve_labels) != len(self.valve_command):
            raise ValueError(f"FrameData.valve_labels has {len(self.valve_labels)} entries, "
                             f"valve_command {len(self.valve_command)}")
        if self.static_tyre_force_n <= 0.0:
            raise ValueError(f"FrameData.static_tyre_force_n must be > 0, got {self.static_tyre_force_n!r}")


# ----------------------------------------------------------------------------------------------
# Geometry (pure): scene coordinates of every moving part
# ----------------------------------------------------------------------------------------------


def _damper_offsets(stroke: float, limits: tuple[float, float], k: float) -> dict[str, float]:
    """Heights inside the damper above the unsprung block's top, for stroke ``stroke``."""
    lo, hi = limits
    inner_bot = _EYE + _WALL
    fp_bot = inner_bot + _H_GAS0 + _AREA_RATIO * k * stroke
    fp_top = fp_bot + _H_FP
    # piston bottom at full compression: the head chamber is then _H_HEAD_MIN tall
    pist_bot_lo = inner_bot + _H_GAS0 + _AREA_RATIO * k * lo + _H_FP + _H_HEAD_MIN
    pist_bot = pist_bot_lo + k * (stroke - lo)
    pist_top = pist_bot + _H_PISTON
    inner_top = pist_bot_lo + k * (hi - lo) + _H_PISTON + _H_ROD_MIN
    tube_top = inner_top + _H_CAP
    rod_len = tube_top - (pist_bot_lo + _H_PISTON) + _ROD_CLEAR
    return {
        "tube_bot": _EYE, "inner_bot": inner_bot, "fp_bot": fp_bot, "fp_top": fp_top,
        "pist_bot": pist_bot, "pist_top": pist_top, "inner_top": inner_top, "tube_top": tube_top,
        "limit_lo": pist_bot_lo, "limit_hi": pist_bot_lo + k * (hi - lo) + _H_PISTON,
        "sprung_bot": pist_top + rod_len,
    }


def _static_top(limits: tuple[float, float], k: float) -> float:
    """Top of the sprung block at static equilibrium (stroke 0), scene units."""
    y_c = _R_TYRE - k * _STATIC_TYRE_DEFLECTION_M
    return y_c + _R_TYRE + _U_CLEAR + _U_H + _damper_offsets(0.0, limits, k)["sprung_bot"] + _S_H


# ----------------------------------------------------------------------------------------------
# Renderer
# ----------------------------------------------------------------------------------------------


def _size(name: str, value: Any) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise ValueError(f"{name} must be an int >= {MIN_SIZE_PX}, got {value!r}")
    if value < MIN_SIZE_PX:
        raise ValueError(f"{name} must be >= {MIN_SIZE_PX} pixels, got {value!r}")
    return int(value)


def _rect(x0: float, y0: float, x1: float, y1: float) -> np.ndarray:
    return np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]])


class Renderer:
    """Draws :class:`FrameData` into ``(height, width, 3)`` uint8 RGB arrays, reusing one figure.

    The static parts (sky, panel, colour bar, legends) are drawn once and cached; each
    :meth:`draw` restores that background and draws only the moving artists on top, so identical
    inputs give identical pixels however many frames came before. ``vertical_scale`` exaggerates
    vertical motions (see the module docstring). Not thread-safe; call :meth:`close` when done
    (or use it as a context manager).
    """

    def __init__(self, width: int = 640, height: int = 480, *, vertical_scale: float = 3.0) -> None:
        self._w = _size("width", width)
        self._h = _size("height", height)
        k = finite("vertical_scale", vertical_scale)
        if k <= 0.0:
            raise ValueError(f"vertical_scale must be > 0, got {vertical_scale!r}")
        self._k = k
        # matplotlib is imported here so that importing FrameData stays cheap.
        from matplotlib import colormaps
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.colors import Normalize
        from matplotlib.figure import Figure

        self._cmap = colormaps[_PRESSURE_CMAP]
        self._norm = Normalize(*PRESSURE_RANGE_PA, clip=True)
        dpi = 100.0
        # +1e-3 px guards against w/dpi*dpi rounding down when Agg truncates the canvas size
        self._fig = Figure(figsize=((self._w + 1e-3) / dpi, (self._h + 1e-3) / dpi), dpi=dpi)
        self._canvas = FigureCanvasAgg(self._fig)
        self._s = min(self._w / 640.0, self._h / 480.0)  # font and line scale
        self._dyn: list[Any] = []  # moving artists, in drawing order
        self._valve_key: tuple[str, ...] | None = None
        self._valve_artists: list[Any] = []  # moving: bar fills and values
        self._valve_static: list[Any] = []  # background: labels and bar tracks
        self._build()
        self._capture_background()

    # -- public -------------------------------------------------------------------------------

    @property
    def width(self) -> int:
        return self._w

    @property
    def height(self) -> int:
        return self._h

    @property
    def vertical_scale(self) -> float:
        return self._k

    def draw(self, snap: FrameData) -> np.ndarray:
        """Return the frame for ``snap`` as a new ``(height, width, 3)`` uint8 array."""
        if self._fig is None:
            raise RuntimeError("Renderer is closed")
        if not isinstance(snap, FrameData):
            raise TypeError(f"snap must be a FrameData, got {type(snap).__name__}")
        self._update_scene(snap)
        self._update_panel(snap)
        self._canvas.restore_region(self._bg)
        for artist in self._dyn:
            if artist.get_visible():
                self._fig.draw_artist(artist)
        for artist in self._valve_artists:
            self._fig.draw_artist(artist)
        buf = np.asarray(self._canvas.buffer_rgba())
        if buf.shape[:2] != (self._h, self._w):  # pragma: no cover - guarded by the figsize nudge
            raise RuntimeError(f"canvas is {buf.shape[1]}x{buf.shape[0]}, expected {self._w}x{self._h}")
        return np.ascontiguousarray(buf[..., :3])

    def close(self) -> None:
        """Release the figure; further :meth:`draw` calls raise ``RuntimeError``."""
        if self._fig is not None:
            self._fig.clear()
            self._fig = self._canvas = self._bg = None
            self._dyn, self._valve_artists, self._valve_static = [], [], []

    def __enter__(self) -> Renderer:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # -- construction -------------------------------------------------------------------------

    def _fs(self, pt: float) -> float:
        return pt * self._s

    def _add(self, artist: Any) -> Any:
        artist.set_animated(True)
        self._dyn.append(artist)
        return artist

    def _build(self) -> None:
        from matplotlib.lines import Line2D
        from matplotlib.patches import Ellipse, FancyBboxPatch, Polygon, Rectangle

        fig, s = self._fig, self._s
        lw = max(0.5, 1.2 * s)
        # sky: a vertical gradient behind everything (static)
        sky = fig.add_axes((0.0, 0.0, 1.0, 1.0), zorder=-1)
        grad = np.linspace(0.0, 1.0, 64)[:, None, None]
        sky.imshow(np.asarray(_SKY_BOTTOM) * (1 - grad) + np.asarray(_SKY_TOP) * grad,
                   aspect="auto", origin="lower", extent=(0, 1, 0, 1), interpolation="bilinear")
        sky.set_axis_off()

        ax = fig.add_axes((0.0, 0.0, 1.0, 1.0))
        ax.set_axis_off()
        ax.patch.set_visible(False)
        self._ax = ax
        nan2 = np.full((4, 2), np.nan)

        def poly(fc: Any, ec: Any = "none", lw_: float = lw, **kw: Any) -> Polygon:
            return self._add(ax.add_patch(Polygon(nan2, closed=True, fc=fc, ec=ec, lw=lw_, **kw)))

        # drawing order = order of creation
        self._spring = self._add(Line2D([], [], color=_SPRING, lw=max(0.8, 2.4 * s),
                                        solid_joinstyle="round", solid_capstyle="round"))
        ax.add_line(self._spring)
        self._rod = poly(_ROD, _STEEL_DARK, lw * 0.7)
        self._tube = poly(_STEEL, _STEEL_DARK)
        self._eye = self._add(ax.add_patch(Ellipse((0, 0), 1, 1, fc=_STEEL, ec=_STEEL_DARK, lw=lw)))
        self._gas = poly("k")
        self._head = poly("k")
        self._rodch = poly("k")
        hatch_ec = (1, 1, 1, 0.9)
        self._hatch_head = poly("none", hatch_ec, 0.0, hatch="xxxx")
        self._hatch_rod = poly("none", hatch_ec, 0.0, hatch="xxxx")
        self._fp = poly("#5a5f66", _STEEL_DARK, lw * 0.7)
        self._piston = poly("#3f444a", "#22262a", lw * 0.7)
        self._port_r = poly("#cfd3d8")  # rebound port through the piston (left of the rod)
        self._port_c = poly("#cfd3d8")  # compression port (right of the rod)
        self._valve_r = poly(_VALVE_SHUT, "#333333", lw * 0.5)  # shims under the piston
        self._valve_c = poly(_VALVE_SHUT, "#333333", lw * 0.5)  # shims on top of the piston
        self._rod_in = poly(_ROD, _STEEL_DARK, lw * 0.7)  # rod inside the rod chamber
        self._cap = poly(_STEEL_DARK)
        self._limits = self._add(Line2D([], [], color=_STEEL_DARK, lw=max(0.8, 2.0 * s),
                                        solid_capstyle="butt"))
        ax.add_line(self._limits)
        self._p_text = [self._add(ax.text(0, 0, "", fontsize=self._fs(7.5), family=_MONO,
                                          ha="left", va="center", color="#1b1b1b"))
                        for _ in range(3)]
        self._unsprung = poly(_UNSPRUNG, _BLOCK_EDGE)
        self._strut = poly(_STEEL_DARK)
        self._tyre = self._add(ax.add_patch(Ellipse((0, 0), 1, 1, fc=_TYRE, ec="none")))
        self._rim = self._add(ax.add_patch(Ellipse((0, 0), 1, 1, fc=_RIM, ec="#7d838a", lw=lw * 0.8)))
        self._hub = self._add(ax.add_patch(Ellipse((0, 0), 1, 1, fc=_HUB, ec="none")))
        self._ground = poly(_GROUND)
        self._surface = self._add(Line2D([], [], color=_GROUND_EDGE, lw=max(0.8, 2.2 * s)))
        ax.add_line(self._surface)
        self._sprung = poly(_SPRUNG, _BLOCK_EDGE)
        self._u_label = self._add(ax.text(0, 0, "unsprung", fontsize=self._fs(7.5), color="white",
                                          ha="center", va="center"))
        self._s_label = self._add(ax.text(0, 0, "sprung mass", fontsize=self._fs(9), color="white",
                                          ha="center", va="center", weight="bold"))
        self._ref = self._add(Line2D([], [], color="#1d2b3a", lw=lw * 0.9, ls=(0, (4, 3)), alpha=0.7))
        ax.add_line(self._ref)
        self._ref_text = self._add(ax.text(0, 0, "static ", fontsize=self._fs(7), color="#1d2b3a",
                                           ha="right", va="center", alpha=0.8))
        self._gap_text = self._add(ax.text(0, 0, "lift-off \u2192", fontsize=self._fs(8), color=_WARN_ON,
                                           ha="right", va="center", weight="bold"))
        # corner label, on the ground (redrawn each frame since the ground is)
        self._add(fig.text(0.012, 0.015, f"vertical motion \u00d7{self._k:g}", fontsize=self._fs(8),
                           color="white", ha="left", va="bottom", weight="bold"))

        # ---- panel (right) ----
        # the panel keeps its 640x480 proportions (scaled by s) in the top-right corner
        pw, ph, margin = 259.0 * s / self._w, _PANEL_PX * s / self._h, 5.0 * s
        hud = fig.add_axes((1.0 - margin / self._w - pw, 1.0 - margin / self._h - ph, pw, ph))
        hud.set_xlim(0, 1)
        hud.set_ylim(0, 1)
        hud.set_axis_off()
        self._hud = hud
        hud.add_patch(FancyBboxPatch((0.0, 0.0), 1.0, 1.0, boxstyle="round,pad=0,rounding_size=0.03",
                                     fc=(1, 1, 1, 0.88), ec=(0.55, 0.6, 0.66), lw=lw * 0.8,
                                     transform=hud.transAxes))
        fs, fs_small = self._fs(8.5), self._fs(7.5)
        hud.text(0.05, _py(17), "quarter car \u00b7 monotube damper", fontsize=self._fs(9),
                 weight="bold", va="center", color="#1d2b3a")
        rows = ("time", "speed", "damper force", "tyre load", "body accel.")
        self._vals = []
        for i, label in enumerate(rows):
            y = _py(42 + 21 * i)
            hud.text(0.05, y, label, fontsize=fs, va="center", color="#333333")
            self._vals.append(self._add(hud.text(0.95, y, "", fontsize=fs, family=_MONO,
                                                 ha="right", va="center", color="#111111")))
        self._valve_top = _py(152)
        hud.text(0.05, self._valve_top, "valve command  (0 soft \u2013 1 firm)", fontsize=fs_small,
                 va="center", color="#555555")
        self._valve_bottom = _py(226)  # valve rows live between _valve_top and this

        # pressure colour bar + legend
        hud.text(0.05, _py(240), "chamber pressure, MPa (abs.)", fontsize=fs_small, va="center",
                 color="#555555")
        x0, y0, w, h = hud.get_position().bounds
        cb = fig.add_axes((x0 + 0.05 * w, y0 + _py(264) * h, 0.9 * w, 12.0 / _PANEL_PX * h))
        cb.imshow(np.linspace(0, 1, 256)[None, :], cmap=self._cmap, aspect="auto",
                  extent=(PRESSURE_RANGE_PA[0] / 1e6, PRESSURE_RANGE_PA[1] / 1e6, 0, 1))
        cb.set_yticks([])
        ticks = np.arange(math.ceil(PRESSURE_RANGE_PA[0] / 1e6), PRESSURE_RANGE_PA[1] / 1e6 + 1e-9)
        cb.set_xticks(ticks)
        cb.tick_params(axis="x", labelsize=self._fs(7), length=2 * s, width=0.6 * s, pad=1.5 * s)
        for sp in cb.spines.values():
            sp.set_linewidth(0.6 * s)
        ly = _py(300)
        hud.add_patch(Rectangle((0.05, ly - 6.5 / _PANEL_PX), 0.07, 13.0 / _PANEL_PX, fc=self._cmap(0.05),
                                ec="white", hatch="xxxx", lw=0))
        hud.text(0.14, ly, "cavitation", fontsize=fs_small, va="center", color="#333333")
        hud.add_patch(Rectangle((0.48, ly - 4.0 / _PANEL_PX), 0.07, 8.0 / _PANEL_PX, fc=_VALVE_OPEN,
                                ec="#333333", lw=lw * 0.5))
        hud.text(0.57, ly, "blow-off open", fontsize=fs_small, va="center", color="#333333")

        # warning badges along the bottom of the panel
        # (grey outlines in the background; a red badge is drawn over one only while it is set)
        self._warn_box, self._warn_text = [], []
        for i, name in enumerate(("LIFT-OFF", "BUMP STOP", "CAVITATION")):
            x = 0.03 + i * 0.317
            for on in (False, True):
                box = hud.add_patch(FancyBboxPatch(
                    (x, _py(346)), 0.3, 26.0 / _PANEL_PX, boxstyle="round,pad=0,rounding_size=0.015",
                    fc=_WARN_ON if on else "none", ec=_WARN_ON if on else _WARN_OFF, lw=lw))
                text = hud.text(x + 0.15, _py(333), name, fontsize=self._fs(7.5), ha="center",
                                va="center", weight="bold", color="white" if on else _WARN_OFF)
            self._warn_box.append(self._add(box))
            self._warn_text.append(self._add(text))

    def _build_valves(self, labels: tuple[str, ...]) -> None:
        from matplotlib.patches import Rectangle

        for a in self._valve_artists:
            a.remove()
        hud, n = self._hud, len(labels)
        for a in self._valve_static:
            a.remove()
        self._valve_artists, self._valve_static, self._valve_fill, self._valve_val = [], [], [], []
        self._valve_key = labels
        if n == 0:
            t = hud.text(0.05, self._valve_top - 20.0 / _PANEL_PX, "passive (no actuated valve)",
                         fontsize=self._fs(8), va="center", color="#777777")
            self._valve_static = [t]
            self._capture_background()
            return
        step = min(20.0 / _PANEL_PX, (self._valve_top - 8.0 / _PANEL_PX - self._valve_bottom) / n)
        fs = self._fs(8 if step >= 18.0 / _PANEL_PX else 6.5)
        for i, label in enumerate(labels):
            y = self._valve_top - 20.0 / _PANEL_PX - i * step
            t = hud.text(0.05, y, label, fontsize=fs, va="center", color="#333333")
            track = hud.add_patch(Rectangle((0.36, y - 0.36 * step), 0.42, 0.72 * step, fc="#e4e7ea",
                                            ec="#9aa1a9", lw=0.6 * self._s))
            fill = hud.add_patch(Rectangle((0.36, y - 0.36 * step), 0.0, 0.72 * step, fc="k", ec="none",
                                           animated=True))
            val = hud.text(0.95, y, "", fontsize=fs, family=_MONO, ha="right", va="center",
                           color="#111111", animated=True)
            self._valve_static += [t, track]
            self._valve_artists += [fill, val]
            self._valve_fill.append(fill)
            self._valve_val.append(val)
        self._capture_background()

    def _capture_background(self) -> None:
        """Draw the static artists (animated ones are skipped) and cache the pixels."""
        self._canvas.draw()
        self._bg = self._canvas.copy_from_bbox(self._fig.bbox)

    # -- per frame ----------------------------------------------------------------------------

    def _update_scene(self, d: FrameData) -> None:
        k, ax = self._k, self._ax
        # view: fixed vertical range; the wheel at _WHEEL_AT of the width; road x in metres
        # (a frame taller than 4:3 shows more sky rather than a larger car)
        y_lo = _Y_BOTTOM
        y_hi = y_lo + (_static_top(d.stroke_limits_m, k) + 0.42 - y_lo) * self._h / (480.0 * self._s)
        xmin, xmax = float(d.road_x_m[0]), float(d.road_x_m[-1])
        spans = [v for v in (-xmin / _WHEEL_AT if xmin < 0 else 0.0,
                             xmax / (1 - _WHEEL_AT) if xmax > 0 else 0.0) if v > 0]
        span = min(spans) if spans else 6.0
        x_lo, x_hi = -_WHEEL_AT * span, (1 - _WHEEL_AT) * span
        ax.set_xlim(x_lo, x_hi)
        ax.set_ylim(y_lo, y_hi)
        a = (self._h / (y_hi - y_lo)) / (self._w / (x_hi - x_lo))  # scene unit -> x data units

        # road: extend flat to the frame edges
        rx = np.concatenate(([min(x_lo, xmin) - 1.0], d.road_x_m, [max(x_hi, xmax) + 1.0]))
        rz = k * np.concatenate(([d.road_z_m[0]], d.road_z_m, [d.road_z_m[-1]]))
        self._ground.set_xy(np.column_stack((np.r_[rx, rx[-1], rx[0]], np.r_[rz, y_lo - 1, y_lo - 1])))
        self._surface.set_data(rx, rz)

        # wheel: centre follows z_unsprung; drawn lifted (a visible gap) when lift_off is set
        y_road = k * d.z_road_m
        y_c = _R_TYRE - k * _STATIC_TYRE_DEFLECTION_M + k * d.z_unsprung_m
        if d.lift_off:
            y_c = max(y_c, y_road + _R_TYRE + _LIFT_GAP_MIN)
        for e, r in ((self._tyre, _R_TYRE), (self._rim, _R_RIM), (self._hub, _R_HUB)):
            e.set_center((0.0, y_c))
            e.width, e.height = 2 * r * a, 2 * r
        if d.lift_off:
            self._gap_text.set_visible(True)
            self._gap_text.set_position((-1.08 * _R_TYRE * a, max(y_c - _R_TYRE, y_road + 0.1)))
        else:
            self._gap_text.set_visible(False)

        # unsprung block on a strut over the tyre
        u_bot = y_c + _R_TYRE + _U_CLEAR
        u_top = u_bot + _U_H
        self._strut.set_xy(_rect(-0.03 * a, y_c, 0.03 * a, u_bot + 0.01))
        self._unsprung.set_xy(_rect(-_U_W / 2 * a, u_bot, _U_W / 2 * a, u_top))
        self._u_label.set_position((-0.09 * a, (u_bot + u_top) / 2))

        # damper, hung from the unsprung block; the rod carries the sprung block
        o = _damper_offsets(d.stroke_m, d.stroke_limits_m, k)
        yd = {key: u_top + v for key, v in o.items()}
        xd, hw, iw = _X_DAMPER * a, _T_W / 2 * a, (_T_W / 2 - _WALL) * a
        rw = _ROD_TO_BORE * (_T_W / 2 - _WALL) * a
        s_bot = yd["sprung_bot"]
        s_top = s_bot + _S_H
        self._tube.set_xy(_rect(xd - hw, yd["tube_bot"], xd + hw, yd["tube_top"]))
        self._eye.set_center((xd, u_top + _EYE / 2))
        self._eye.width, self._eye.height = 0.06 * a, _EYE * 1.4
        self._gas.set_xy(_rect(xd - iw, yd["inner_bot"], xd + iw, yd["fp_bot"]))
        self._fp.set_xy(_rect(xd - iw, yd["fp_bot"], xd + iw, yd["fp_top"]))
        self._head.set_xy(_rect(xd - iw, yd["fp_top"], xd + iw, yd["pist_bot"]))
        self._rodch.set_xy(_rect(xd - iw, yd["pist_top"], xd + iw, yd["inner_top"]))
        self._hatch_head.set_xy(self._head.get_xy())
        self._hatch_rod.set_xy(self._rodch.get_xy())
        self._hatch_head.set_visible(d.cavitating_head)
        self._hatch_rod.set_visible(d.cavitating_rod)
        for patch, p in ((self._gas, d.p_gas_pa), (self._head, d.p_head_pa), (self._rodch, d.p_rod_pa)):
            patch.set_facecolor(self._cmap(self._norm(p)))
        pb, pt = yd["pist_bot"], yd["pist_top"]
        self._piston.set_xy(_rect(xd - iw, pb, xd + iw, pt))
        self._rod_in.set_xy(_rect(xd - rw, pt, xd + rw, yd["tube_top"]))
        self._rod.set_xy(_rect(xd - rw, pt, xd + rw, s_bot + 0.01))
        self._cap.set_xy(_rect(xd - hw, yd["inner_top"], xd + hw, yd["tube_top"]))
        # valves: a port through the piston and a shim disc that lifts off it when blown off
        mid = (rw + iw) / 2  # port centre, either side of the rod
        pw, dw, dh, gap = 0.14 * (iw - rw), 0.40 * (iw - rw), 0.015, 0.022
        for port, disc, sign, is_open, face in (
                (self._port_r, self._valve_r, -1.0, d.blowoff_open_rebound, pb),
                (self._port_c, self._valve_c, 1.0, d.blowoff_open_compression, pt)):
            cx = xd + sign * mid
            port.set_xy(_rect(cx - pw, pb + 0.006, cx + pw, pt - 0.006))
            off = gap if is_open else 0.0
            if face is pb:  # disc under the piston, opens downwards
                disc.set_xy(_rect(cx - dw, pb - dh - off, cx + dw, pb - off))
            else:  # disc on top, opens upwards
                disc.set_xy(_rect(cx - dw, pt + off, cx + dw, pt + dh + off))
            disc.set_facecolor(_VALVE_OPEN if is_open else _VALVE_SHUT)
            port.set_facecolor(_VALVE_OPEN if is_open else "#cfd3d8")
        # bump-stop marks on the tube wall: where the piston faces sit at the stroke limits
        lx0, lx1 = xd - hw - 0.035 * a, xd - hw
        y1, y2 = u_top + o["limit_lo"], u_top + o["limit_hi"]
        self._limits.set_data([lx0, lx1, np.nan, lx0, lx1], [y1, y1, np.nan, y2, y2])
        self._limits.set_color(_WARN_ON if d.bump_stop else _STEEL_DARK)
        # chamber pressures next to the tube, at the chamber centres but at least a line apart
        tx = xd + hw + 0.025 * a
        line = 1.25 * self._fs(7.5) / 72.0 * 100.0 * (y_hi - y_lo) / self._h  # one text line, scene units
        y_gas = (yd["inner_bot"] + yd["fp_bot"]) / 2
        y_head = max((yd["fp_top"] + pb) / 2, y_gas + line)
        y_rod = max((pt + yd["inner_top"]) / 2, y_head + line)
        for text, name, y, p, cav in ((self._p_text[0], "rod ", y_rod, d.p_rod_pa, d.cavitating_rod),
                                      (self._p_text[1], "head", y_head, d.p_head_pa, d.cavitating_head),
                                      (self._p_text[2], "gas ", y_gas, d.p_gas_pa, False)):
            text.set_position((tx, y))
            text.set_text(f"{name} {p / 1e6:4.2f} MPa" + (" cav." if cav else ""))
            text.set_color(_WARN_ON if cav else "#1b1b1b")

        # spring between the blocks
        xs = _X_SPRING * a
        n = 2 * _SPRING_COILS
        ys = np.linspace(u_top + _SPRING_END, s_bot - _SPRING_END, n + 1)
        zig = xs + (_SPRING_W / 2) * a * np.r_[0.0, np.tile([-1.0, 1.0], _SPRING_COILS)[: n - 1], 0.0]
        self._spring.set_data(np.r_[xs, zig, xs], np.r_[u_top, ys, s_bot])

        # sprung block and its static-height reference
        self._sprung.set_xy(_rect(-_S_W / 2 * a, s_bot, _S_W / 2 * a, s_top))
        self._s_label.set_position((0.0, (s_bot + s_top) / 2))
        y_ref = s_top - k * d.z_sprung_m
        self._ref.set_data([-(_S_W / 2 + 0.12) * a, (_S_W / 2 + 0.12) * a], [y_ref, y_ref])
        self._ref_text.set_position((-(_S_W / 2 + 0.12) * a, y_ref))

    def _update_panel(self, d: FrameData) -> None:
        load = 100.0 * d.tyre_force_n / d.static_tyre_force_n
        values = (f"{d.time_s:8.2f} s", f"{d.speed_mps * 3.6:6.1f} km/h", f"{d.damper_force_n:+7.0f} N",
                  f"{load:5.0f} % static", f"{d.sprung_acc_mps2:+6.2f} m/s\u00b2")
        for text, v in zip(self._vals, values):
            text.set_text(v)
        self._vals[3].set_color(_WARN_ON if d.lift_off else "#111111")
        if d.valve_labels != self._valve_key:
            self._build_valves(d.valve_labels)
        for fill, val, c in zip(self._valve_fill, self._valve_val, d.valve_command):
            fill.set_width(0.42 * c)
            fill.set_facecolor(tuple(_BAR_SOFT + (_BAR_FIRM - _BAR_SOFT) * c))
            val.set_text(f"{c:4.2f}")
        for box, text, on in zip(self._warn_box, self._warn_text,
                                 (d.lift_off, d.bump_stop, d.cavitating_rod or d.cavitating_head)):
            box.set_visible(on)
            text.set_visible(on)


def render_frame(snap: FrameData, width: int = 640, height: int = 480) -> np.ndarray:
    """One ``(height, width, 3)`` uint8 RGB frame of ``snap`` (a fresh :class:`Renderer`).

    For a sequence of frames keep a :class:`Renderer` instead: building the figure costs more
    than drawing a frame.
    """
    renderer = Renderer(width, height)
    try:
        return renderer.draw(snap)
    finally:
        renderer.close()
