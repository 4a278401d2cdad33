"""Dyno plots of rig runs, in the spirit of the thesis's Figs. 3.2-3.19.

Both functions draw on a fresh :class:`matplotlib.figure.Figure` with the Agg canvas, so
they never touch pyplot's global state or the user's interactive backend, and they return
the path of the PNG written.

Sign conventions follow :mod:`shockenv.damper`: ``x`` and ``v`` are positive in extension
(rebound), the rig force is positive in tension.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:  # matplotlib and the rig are imported lazily, inside the functions
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from .rig import RigResult

__all__ = ["plot_rig", "plot_sweep"]

#: flow columns of panel (d): (column, label, colour, line style); rebound solid, compression dashed
_FLOWS = (
    ("q_port_r", "port, rebound", "C0", "-"),
    ("q_bleed_r", "bleed, rebound", "C1", "-"),
    ("q_blowoff_r", "blow-off, rebound", "C2", "-"),
    ("q_port_c", "port, compression", "C0", "--"),
    ("q_bleed_c", "bleed, compression", "C1", "--"),
    ("q_blowoff_c", "blow-off, compression", "C2", "--"),
)
_M3PS_TO_CM3PS = 1e6


def _new_figure(width_in: float, height_in: float) -> Figure:
    """A pyplot-free figure on the Agg canvas, laid out by constrained layout."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width_in, height_in), dpi=110, layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def _save(fig: Figure, path: str | Path) -> Path:
    path = Path(path)
    fig.savefig(path, format="png")
    return path


def _case_label(result: RigResult) -> str:
    return str(getattr(result.stroke, "label", "rig run"))


def _run_description(result: RigResult) -> str:
    """Damper set, fidelity and solver of a run, e.g. ``thesis_monotube, full, fast solver``."""
    return f"{result.damper.params.name}, {result.damper.fidelity} fidelity, {result.solver} solver"


def _magnify(small: np.ndarray, reference: np.ndarray) -> int:
    """Power-of-ten factor that makes ``small`` visible next to ``reference`` (1 if it already is)."""
    peak_small = float(np.max(np.abs(small), initial=0.0))
    span = float(np.ptp(reference)) if reference.size else 0.0
    if peak_small == 0.0 or span == 0.0 or peak_small >= 0.05 * span:
        return 1
    # the largest power of ten keeping the magnified trace within ~30 % of the reference span
    return int(10 ** max(math.floor(math.log10(0.3 * span / peak_small)), 0))


def _times_label(label: str, factor: int) -> str:
    return label if factor == 1 else f"{label} \N{MULTIPLICATION SIGN}{factor:g}"


def _style(ax: Axes, xlabel: str, ylabel: str, title: str) -> None:
    from matplotlib.ticker import MaxNLocator

    # at most ~6 round ticks: keeps long labels such as -0.075 apart
    ax.xaxis.set_major_locator(MaxNLocator(nbins=6, steps=[1, 2, 2.5, 5, 10]))
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title, loc="left", fontsize="medium")
    ax.grid(True, alpha=0.3)


def plot_rig(result: RigResult, path: str | Path, title: str | None = None) -> Path:
    """Plot one rig run on four panels and write a PNG.

    Panels: (a) force-displacement, (b) force-velocity with the force components (total,
    gas, damping, shear), (c) chamber and gas pressures against time, (d) orifice and
    leakage flows against time. The whole run is plotted. A component far smaller than the
    rest (the film shear force, the gap leakage) is magnified by a power of ten, which its
    legend entry states.

    Parameters
    ----------
    result : shockenv.rig.RigResult
        The recorded run.
    path : str or pathlib.Path
        The PNG to write (overwritten).
    title : str, optional
        Figure title; default names the stroke, damper set, fidelity and solver.

    Returns
    -------
    pathlib.Path
        ``path``.
    """
    t = result.column("time")
    x_mm = result.column("x") * 1e3
    v = result.column("v")
    force = result.column("force_rig")

    fig = _new_figure(12.0, 8.5)
    (ax_fx, ax_fv), (ax_p, ax_q) = fig.subplots(2, 2)
    fig.suptitle(title or f"Rig run: {_case_label(result)} ({_run_description(result)})")

    # (a) force-displacement, with the starting point marked
    ax_fx.plot(x_mm, force, color="k", lw=1.5)
    ax_fx.plot(x_mm[0], force[0], "o", color="k", ms=5, label=f"start (rest), {force[0]:.0f} N")
    ax_fx.legend(loc="best", fontsize="small")
    _style(ax_fx, "displacement x [mm] (+ extension)", "rig force [N] (+ tension)", "(a) force-displacement")

    # (b) force-velocity and its components (sum = total, Eq. 2.173)
    shear = result.column("force_shear")
    k_shear = _magnify(shear, force)
    ax_fv.plot(v, force, color="k", lw=1.8, label="total")
    ax_fv.plot(v, result.column("force_gas"), color="C3", lw=1.2, label="gas")
    ax_fv.plot(v, result.column("force_damping"), color="C0", lw=1.2, label="damping")
    ax_fv.plot(v, k_shear * shear, color="C2", lw=1.2, label=_times_label("shear", k_shear))
    ax_fv.axhline(0.0, color="0.5", lw=0.6)
    ax_fv.axvline(0.0, color="0.5", lw=0.6)
    ax_fv.legend(loc="best", fontsize="small")
    _style(ax_fv, "velocity v [m/s] (+ extension)", "force [N] (+ tension)", "(b) force-velocity and components")

    # (c) pressures
    for name, label, colour in (("p_r", "rod side $p_r$", "C0"), ("p_h", "head side $p_h$", "C3"),
                                ("p_g", "gas $p_g$", "C2")):
        ax_p.plot(t, result.column(name) * 1e-6, color=colour, lw=1.3, label=label)
    ax_p.legend(loc="best", fontsize="small")
    _style(ax_p, "time t [s]", "absolute pressure [MPa]", "(c) pressures")

    # (d) flows through the valves and the piston gap
    flows_cm3ps = {name: result.column(name) * _M3PS_TO_CM3PS for name, *_ in _FLOWS}
    lines = {name: ax_q.plot(t, flows_cm3ps[name], color=colour, ls=style, lw=1.2, label=label)[0]
             for name, label, colour, style in _FLOWS}
    leak = result.column("q_leak") * _M3PS_TO_CM3PS
    k_leak = _magnify(leak, np.concatenate(list(flows_cm3ps.values())))
    lines["q_leak"], = ax_q.plot(t, k_leak * leak, color="k", ls=":", lw=1.2,
                                 label=_times_label("gap leakage", k_leak) + " (+ rod\u2192head)")
    # two legend columns: rebound valve and leakage | compression valve
    order = [lines[k] for k in ("q_port_r", "q_bleed_r", "q_blowoff_r", "q_leak", "q_port_c", "q_bleed_c",
                                "q_blowoff_c")]
    ax_q.legend(handles=order, loc="best", fontsize="x-small", ncol=2)
    _style(ax_q, "time t [s]", "flow [cm$^3$/s]", "(d) flows (each in its own direction)")

    return _save(fig, path)


def _distinct(results: Sequence[RigResult], key: Any) -> bool:
    return len({key(r) for r in results}) > 1


def plot_sweep(results: Sequence[RigResult], path: str | Path, title: str | None = None) -> Path:
    """Overlay several rig runs and write a PNG (thesis Figs. 3.10-3.19).

    Panels: force-displacement, total force-velocity and damping force-velocity (the
    pressure-difference component ``A_r (p_r - p_h)``, without the gas offset), one colour per
    run. Legend entries are the stroke labels, extended by the damper set, fidelity or solver
    where those differ between the runs.

    Parameters
    ----------
    results : sequence of shockenv.rig.RigResult
        The runs, in legend order (at least one).
    path : str or pathlib.Path
        The PNG to write (overwritten).
    title : str, optional
        Figure title; default names what the runs have in common.

    Returns
    -------
    pathlib.Path
        ``path``.

    Raises
    ------
    ValueError
        If ``results`` is empty.
    """
    results = list(results)
    if not results:
        raise ValueError("plot_sweep needs at least one RigResult")
    from matplotlib import colormaps

    # legend labels: stroke plus whatever distinguishes the runs
    extra = [key for key in (lambda r: r.damper.params.name, lambda r: r.damper.fidelity, lambda r: r.solver)
             if _distinct(results, key)]
    labels = [", ".join([_case_label(r), *(str(key(r)) for key in extra)]) for r in results]
    n = len(results)
    colours = (colormaps["tab10"].colors[:n] if n <= 10
               else colormaps["viridis"](np.linspace(0.0, 0.9, n)))

    fig = _new_figure(15.0, 5.4)
    ax_fx, ax_fv, ax_dv = fig.subplots(1, 3)
    if title is None:
        first = results[0]
        common = [part for part, key in ((first.damper.params.name, lambda r: r.damper.params.name),
                                         (f"{first.damper.fidelity} fidelity", lambda r: r.damper.fidelity),
                                         (f"{first.solver} solver", lambda r: r.solver))
                  if not _distinct(results, key)]
        title = f"Rig sweep, {n} runs" + (f" ({', '.join(common)})" if common else "")
    fig.suptitle(title)

    for result, label, colour in zip(results, labels, colours):
        x_mm = result.column("x") * 1e3
        v = result.column("v")
        force = result.column("force_rig")
        ax_fx.plot(x_mm, force, color=colour, lw=1.3, label=label)
        ax_fv.plot(v, force, color=colour, lw=1.3, label=label)
        ax_dv.plot(v, result.column("force_damping"), color=colour, lw=1.3, label=label)
    for ax in (ax_fv, ax_dv):
        ax.axhline(0.0, color="0.5", lw=0.6)
        ax.axvline(0.0, color="0.5", lw=0.6)
    _style(ax_fx, "displacement x [mm] (+ extension)", "rig force [N] (+ tension)", "(a) force-displacement")
    _style(ax_fv, "velocity v [m/s] (+ extension)", "rig force [N] (+ tension)", "(b) force-velocity, total")
    _style(ax_dv, "velocity v [m/s] (+ extension)", "damping force $A_r(p_r - p_h)$ [N]",
           "(c) damping component-velocity")
    ax_fx.legend(loc="best", fontsize="small" if n <= 6 else "x-small")
    return _save(fig, path)
