"""Plots: the Pareto plane with the passive front, per-class front-relative gains, ratio bars vs
passive_nominal, transmissibility over a sweep, time traces over a hump (matplotlib, no pyplot)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from shockenv.metrics import METRICS

from .lineup import REFERENCE
from .metrics import KEY_METRICS

#: marker per signal class (oracle rows are bounds, not baselines)
_MARKERS = {"none": "s", "oracle": "*"}


def _figure(width_in: float, height_in: float):
    """A pyplot-free figure on the Agg canvas (no global matplotlib state)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width_in, height_in), dpi=110, layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def _colours(n: int) -> list:
    from matplotlib import colormaps

    cmap = colormaps["tab10"] if n <= 10 else colormaps["tab20"]
    return [cmap(i % cmap.N) for i in range(n)]


def _label(result: Any, c: str) -> str:
    return f"{c} [{result.signals.get(c, {}).get('signal_class', '?')}]"


def plot_pareto(result: Any, path: str | Path, split: str = "test") -> Path:
    """The (a_w, tyre load) plane in % of passive_nominal: every passive setting, the front, each law
    front (:mod:`.law_front`) and each controller with its 95 % CI cross (oracle rows as stars)."""
    fr = result.front[split]
    gains = result.front_gains[split]
    fig = _figure(9.5, 7.0)
    ax = fig.add_subplot()
    sweep = [(v["aw_pct"], v["tyre_pct"]) for n, v in fr["settings"].items()
             if n.startswith("firmness_")]
    grid = [(v["aw_pct"], v["tyre_pct"]) for n, v in fr["settings"].items() if n.startswith("valves_")]
    if grid:
        ax.scatter(*zip(*grid), s=18, marker="x", color="0.6", label="passive: blow-off x bleed grid", zorder=2)
    if sweep:
        ax.plot(*zip(*sweep), "o-", ms=4, lw=0.8, color="0.45", label="passive: firmness sweep (0 soft .. 1 firm)",
                zorder=2)
        ax.annotate("soft", sweep[0], textcoords="offset points", xytext=(5, 5), fontsize="small", color="0.35")
        ax.annotate("firm", sweep[-1], textcoords="offset points", xytext=(5, -12), fontsize="small", color="0.35")
    ax.plot(fr["front_aw_pct"], fr["front_tyre_pct"], "-", lw=2.2, color="k", label="passive Pareto front", zorder=3)
    for (law, lf), style in zip(result.law_fronts.get(split, {}).items(), ("--", "-.", ":")):
        pts = [(v["aw_pct"], v["tyre_pct"]) for v in lf["settings"].values()]
        ax.scatter(*zip(*pts), s=10, marker=".", color="0.3", zorder=2)
        ax.plot(lf["front_aw_pct"], lf["front_tyre_pct"], style, lw=1.6, color="0.2", zorder=3,
                label=f"front of {law} ({len(pts)} settings of its gains: dots)")
    others = [c for c in result.controllers if not c.startswith("passive_")]
    for c, colour in zip(others, _colours(len(others))):
        g = gains[c]
        x, y = g["aw_pct"], g["tyre_pct"]
        sig = result.signals[c]["signal_class"]
        xerr = [[x["mean"] - x["ci_lo"]], [x["ci_hi"] - x["mean"]]] if x["ci_lo"] is not None else None
        yerr = [[y["mean"] - y["ci_lo"]], [y["ci_hi"] - y["mean"]]] if y["ci_lo"] is not None else None
        ax.errorbar(x["mean"], y["mean"], xerr=xerr, yerr=yerr, fmt=_MARKERS.get(sig, "o"),
                    ms=13 if sig == "oracle" else 7, color=colour, capsize=3, lw=1.2, zorder=4,
                    label=f"{c} [{sig}]: a_w gain {g['aw_gain_pts']['mean']:+.1f} pts")
    nom = gains[REFERENCE]
    ax.plot(nom["aw_pct"]["mean"], nom["tyre_pct"]["mean"], "D", ms=8, mfc="white", mec="k", zorder=5,
            label=f"{REFERENCE} (100 %, 100 %)")
    ax.set_xlabel("a_w r.m.s. (ISO 2631 Wk) [% of passive_nominal on the same road]  (lower: more comfort)")
    ax.set_ylabel("dynamic tyre load r.m.s. [% of passive_nominal]  (lower: better grip)")
    ax.set_title(f"suite {result.suite.name}, {split} split: {fr['n_scenarios']} ISO 8608 roads, "
                 f"{len(fr['settings'])} passive settings; crosses: 95 % CI")
    ax.grid(alpha=0.3)
    ax.legend(fontsize="small", loc="best", framealpha=0.9)
    path = Path(path)
    fig.savefig(path, format="png")
    return path


def plot_class_gains(result: Any, path: str | Path, split: str = "test") -> Path:
    """Grouped bars: a_w gain at equal tyre load vs the passive front per ISO class, with 95 % CIs."""
    per = result.class_gains[split]
    classes = list(per)
    ctrls = [c for c in result.controllers if not c.startswith("passive_")]
    fig = _figure(12.0, 5.0)
    ax = fig.add_subplot()
    width = 0.8 / max(len(ctrls), 1)
    x = np.arange(len(classes))
    for i, (c, colour) in enumerate(zip(ctrls, _colours(len(ctrls)))):
        g = [per[k][c]["aw_gain_pts"] for k in classes]
        mean = np.array([d["mean"] for d in g], dtype=float)
        lo = np.array([d["ci_lo"] if d["ci_lo"] is not None else np.nan for d in g], dtype=float)
        hi = np.array([d["ci_hi"] if d["ci_hi"] is not None else np.nan for d in g], dtype=float)
        err = np.vstack([mean - lo, hi - mean])
        ax.bar(x - 0.4 + (i + 0.5) * width, mean, width, yerr=np.nan_to_num(err), capsize=2, color=colour,
               error_kw={"ecolor": "0.25", "lw": 1.0}, label=f"{c}\n[{result.signals[c]['signal_class']}]",
               hatch="//" if result.signals[c]["signal_class"] == "oracle" else None)
    ax.axhline(0.0, color="k", lw=0.8)
    ax.set_xticks(x, [f"class {k}\n({per[k][ctrls[0]]['n'] if ctrls else 0} roads)" for k in classes])
    ax.set_ylabel("a_w gain at equal tyre load vs passive front [pts]\n(+: better than the best passive damper)")
    ax.set_title(f"suite {result.suite.name}, {split} split: front-relative gain per ISO 8608 class (95 % CI)")
    ax.grid(axis="y", alpha=0.3)
    fig.legend(*ax.get_legend_handles_labels(), loc="outside right upper", fontsize="small", title="controller [signals]",
               title_fontsize="small")
    path = Path(path)
    fig.savefig(path, format="png")
    return path


def plot_bars(result: Any, path: str | Path, split: str = "test") -> Path:
    """Grouped bars: the key metrics of each controller over ``split``, normalised to passive nominal."""
    split = split if split in result.aggregates else "all"
    agg = result.aggregates[split]
    labels = {m.key: m.label for m in METRICS}
    fig = _figure(11.0, 4.8)
    ax = fig.add_subplot()
    n_c = len(result.controllers)
    width = 0.8 / n_c
    x = np.arange(len(KEY_METRICS))
    for i, (c, colour) in enumerate(zip(result.controllers, _colours(n_c))):
        ratio = [1.0 + agg[c]["mean_relative_pct"][k] / 100.0 for k in KEY_METRICS]
        ax.bar(x - 0.4 + (i + 0.5) * width, ratio, width, label=_label(result, c), color=colour)
    ax.axhline(1.0, color="k", lw=0.8)
    ax.set_xticks(x, [labels[k] for k in KEY_METRICS])
    ax.set_ylabel(f"relative to {REFERENCE} [-]")
    n = next(iter(agg.values()))["n_scenarios"]
    ax.set_title(f"suite {result.suite.name}, {split} split ({n} scenarios): mean of per-scenario ratios "
                 f"to {REFERENCE} (secondary: see the Pareto plot)")
    ax.grid(axis="y", alpha=0.3)
    fig.legend(*ax.get_legend_handles_labels(), loc="outside lower center", ncol=min(n_c, 3), fontsize="small")
    path = Path(path)
    fig.savefig(path, format="png")
    return path


def plot_transmissibility(result: Any, scenario: str, path: str | Path) -> Path:
    """|a_s / z_r| and |dF_t / z_r| against frequency on log-log axes, the invariant frequency marked."""
    data = result.transmissibility[scenario]
    sc = result.suite[scenario]
    f_inv = result.env["invariant_frequency_hz"]
    fig = _figure(11.0, 5.2)
    axes = fig.subplots(1, 2)
    for c, colour in zip(result.controllers, _colours(len(result.controllers))):
        if c not in data:
            continue
        d = data[c]
        axes[0].loglog(d["f_hz"], d["acc_gain"], color=colour, label=_label(result, c))
        axes[1].loglog(d["f_hz"], d["tyre_gain"] * 1e-3, color=colour, label=_label(result, c))
    for ax, ylabel in zip(axes, ("|a_s / z_r| [(m/s²)/m]", "|ΔF_t / z_r| [kN/m]")):
        ax.axvline(f_inv, color="k", ls="--", lw=0.9)
        ax.text(f_inv, 0.98, f"√(k_t/m_u)/2π = {f_inv:.1f} Hz ", transform=ax.get_xaxis_transform(),
                fontsize="small", ha="right", va="top",
                bbox={"fc": "white", "ec": "none", "alpha": 0.8, "pad": 1.0})
        ax.set_xlabel("frequency [Hz]")
        ax.set_ylabel(ylabel)
        ax.grid(True, which="both", alpha=0.3)
    axes[0].set_title("sprung-mass acceleration")
    axes[1].set_title("dynamic tyre load")
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncol=min(len(labels), 3), fontsize="small")
    mode = sc.amplitude_mode or "displacement"
    fig.suptitle(f"{scenario}: swept sine {sc.f_start_hz:g}-{sc.f_end_hz:g} Hz, {sc.amplitude_m * 1e3:g} mm "
                 f"(constant {mode}), {sc.speed_mps:g} m/s; Welch H1, 1/6-octave bands")
    path = Path(path)
    fig.savefig(path, format="png")
    return path


def plot_hump(result: Any, scenario: str, path: str | Path) -> Path:
    """Body acceleration, dynamic tyre load, travel and valve position over a speed hump, per controller."""
    data = result.traces[scenario]
    sc = result.suite[scenario]
    f_static = result.env["static_tyre_force_n"]
    fig = _figure(10.0, 9.0)
    axes = fig.subplots(4, 1, sharex=True)
    for c, colour in zip(result.controllers, _colours(len(result.controllers))):
        if c not in data:
            continue
        d = data[c]
        t = d["time_s"]
        axes[0].plot(t, d["acc_sprung_mps2"], color=colour, lw=1.0, label=_label(result, c))
        axes[1].plot(t, d["tyre_force_n"] / f_static - 1.0, color=colour, lw=1.0)
        axes[2].plot(t, d["travel_m"] * 1e3, color=colour, lw=1.0)
        axes[3].plot(t, d["valve_position"].mean(axis=1), color=colour, lw=1.0)
    for ax, ylabel in zip(axes, ("body acc. [m/s²]", "(F_t - F_static)/F_static [-]",
                                 "travel [mm] (+ extension)", "valve position [0 soft..1 firm]")):
        ax.axvspan(sc.event_start_s, sc.event_end_s, color="0.85", lw=0)
        ax.set_ylabel(ylabel)
        ax.grid(alpha=0.3)
    axes[3].set_xlabel("time [s] (grey: tyre on the hump)")
    axes[0].legend(ncol=2, fontsize="x-small")
    fig.suptitle(f"{scenario}: {sc.describe()}")
    path = Path(path)
    fig.savefig(path, format="png")
    return path
