"""The outputs: results.json, results.csv, summary.md (front-relative tables first), traces.npz, plots."""

from __future__ import annotations

import csv
import dataclasses
import json
import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from shockenv.config import to_mapping
from shockenv.metrics import METRICS

from ._json import jsonable
from .lineup import REFERENCE

#: what each split is for (printed beside its tables)
SPLIT_USE = {"tuning": "fit gains and train only", "validation": "for choices (configs, seeds, law structure)",
             "test": "reported; never used for a choice"}


def rows(result: Any) -> list[dict[str, Any]]:
    """One flat row per controller x scenario, CSV columns with units."""
    out = []
    for c in result.controllers:
        for sc in result.scenarios:
            row: dict[str, Any] = {"controller": c, "signals": result.signals.get(c, {}).get("signal_class", ""),
                                   "scenario": sc.name, "split": sc.split, "kind": sc.kind,
                                   "speed [m/s]": sc.speed_mps, "duration [s]": sc.duration_s}
            for m in METRICS:
                row[m.key] = result.metrics[c][sc.name][m.key]
            for m in METRICS:
                row[f"{m.key} vs {REFERENCE} [%]"] = result.relative_pct[c][sc.name][m.key]
            row["failure"] = result.failures.get(c, {}).get(sc.name, "")
            out.append(row)
    return out


def to_dict(result: Any) -> dict[str, Any]:
    """The JSON document (NaN as null; traces are in traces.npz). Every number sits under its split."""
    return jsonable({
        "schema": 2,
        "suite": to_mapping(result.suite),
        "reference": REFERENCE,
        "report_split": result.report_split(),
        "controllers": list(result.controllers),
        "signals": result.signals,
        "controller_params": result.controller_params,
        "env": result.env,
        "metric_definitions": [dataclasses.asdict(m) for m in METRICS],
        "passive_front": result.front,
        "passive_front_note": result.front_note,
        "front_gains": result.front_gains,
        "bootstrap": result.bootstrap,
        "front_gains_by_class": result.class_gains,
        "law_fronts": result.law_fronts,
        "law_front_settings": result.law_front_settings,
        "law_front_metrics": result.law_front_metrics,
        "vs_reference": result.vs_reference,
        "metrics": result.metrics,
        "front_metrics": result.front_metrics,
        "relative_pct": result.relative_pct,
        "aggregates": result.aggregates,
        "transmissibility": result.transmissibility,
        "failures": result.failures,
        "workers": result.workers,
        "engine": result.engine,
        "elapsed_s": result.elapsed_s,
    })


def _ci(d: Mapping[str, Any] | None, spec: str = "+.1f") -> str:
    if not d or d.get("mean") is None or not math.isfinite(d["mean"]):
        return "n/a"
    lo, hi = d.get("ci_lo"), d.get("ci_hi")
    if lo is None or hi is None or not (math.isfinite(lo) and math.isfinite(hi)):
        return f"{d['mean']:{spec}} [n/a]"
    return f"{d['mean']:{spec}} [{lo:{spec}}, {hi:{spec}}]"


def _label(result: Any, c: str) -> str:
    sig = result.signals.get(c, {}).get("signal_class", "?")
    return f"{c} (bound)" if sig == "oracle" and c.startswith("oracle") else c


def _flags(g: Mapping[str, Any]) -> str:
    out = []
    t = g["travel_vs_compared_pct"]["mean"]
    if t is not None and math.isfinite(t) and t > 10.0:
        out.append(f"travel {t:+.0f} %")
    if g["bump_stop_new_scenarios"]:
        out.append(f"bump stops on {len(g['bump_stop_new_scenarios'])} road(s)")
    if g["compared"]["clamped"]:
        out.append("beyond the front's end")
    return "; ".join(out) if out else ""


#: how to read the front table (printed once)
FRONT_LEGEND = ("Gains are points of the (a_w r.m.s., tyre-load r.m.s.) plane, each in % of passive_nominal on "
                "the same road: `+` = better than the best fixed passive setting at equal tyre load (a_w gain) "
                "or at equal a_w (tyre-load gain). Cells: mean [95 % CI], paired bootstrap over the roads with "
                "the front recomputed on each resample; a gain whose interval holds 0 is no measured difference. "
                "Travel: peak travel vs the compared passive point (mean of per-road ratios); flags: more than "
                "+10 % travel, bump-stop contacts on roads where that passive point has none. Signals: what the "
                "controller reads (oracle: true states no car measures; a bound, not a baseline).")


def headline_markdown(result: Any) -> str:
    """What the CLI prints: the report split's front-relative table and per-class gains (or its
    vs-passive_nominal table without a front)."""
    split = result.report_split()
    lines = [f"# suite `{result.suite.name}`, split {split}", ""]
    if split in result.front_gains:
        lines += [FRONT_LEGEND, ""] + front_sections(result, split)
    elif split in result.vs_reference:
        lines += reference_table(result, split)
    return "\n".join(lines)


def front_table(result: Any, split: str) -> list[str]:
    """The headline table: gains vs the passive front on the split's ISO roads."""
    fr = result.front[split]
    gains = result.front_gains[split]
    lines = [f"## {split}: gains vs the passive Pareto front ({fr['n_scenarios']} ISO 8608 roads; {SPLIT_USE[split]})",
             "",
             "| controller | signals | a_w gain at equal tyre load [pts] | tyre-load gain at equal a_w [pts] "
             "| peak travel vs front point [%] | flags |",
             "|---|---|---:|---:|---:|---|"]
    for c in result.controllers:
        g = gains[c]
        a, t = g["aw_gain_pts"], g["tyre_gain_pts"]
        flags = "; ".join(dict.fromkeys(f for f in (*_flags(a).split("; "), *_flags(t).split("; ")) if f))
        lines.append(f"| {_label(result, c)} | {result.signals[c]['signal_class']} | {_ci(a)} | {_ci(t)} "
                     f"| {_ci(a['travel_vs_compared_pct'], '+.0f')} | {flags} |")
    lines.append("")
    return lines


#: name prefixes of learned policies (shockenv evaluate: SB3 and RLlib runs)
LEARNED_PREFIXES = ("sb3_", "rllib_")


def difference_table(result: Any, split: str) -> list[str]:
    """Each learned policy's a_w gain at equal tyre load minus each other controller's (paired
    over the roads, the front recomputed on each resample); empty without a learned policy."""
    gains = result.front_gains[split]
    learned = [c for c in result.controllers if c.startswith(LEARNED_PREFIXES)]
    if not learned:
        return []
    others = [c for c in result.controllers if c not in learned and c != "passive_nominal"]
    lines = [f"## {split}: learned policy minus each law, a_w gain at equal tyre load [pts]", "",
             "Mean [95 % CI] of the paired difference (the same resamples of the roads and of the front); "
             "an interval above 0 is a measured win.", "",
             "| policy | " + " | ".join(f"- {o}" for o in others) + " |",
             "|---|" + "---:|" * len(others)]
    for c in learned:
        cells = []
        for o in others:
            d = gains[c]["aw_gain_minus"][o]
            cell = _ci(d)
            cells.append(f"**{cell}**" if d.get("excludes_zero") and d["ci_lo"] > 0 else cell)
        lines.append(f"| {c} | " + " | ".join(cells) + " |")
    lines.append("")
    return lines


def front_sections(result: Any, split: str) -> list[str]:
    """The split's front-relative tables: gains, learned policies minus laws, gains against each
    law's own front, gains per ISO class."""
    return (front_table(result, split) + difference_table(result, split) + law_front_tables(result, split)
            + class_table(result, split))


def law_front_tables(result: Any, split: str) -> list[str]:
    """Per law front (:mod:`.law_front`): every controller's a_w gain against the law's settings at
    equal tyre load, and the law's front points."""
    lines: list[str] = []
    for law, lf in result.law_fronts.get(split, {}).items():
        grid = _law_grid(result.law_front_settings[law])
        lines += [f"## {split}: a_w gain vs the front of `{law}` at equal tyre load [pts] ({len(lf['settings'])} "
                  f"settings of its gains: {grid}; the rest as tuned)", "",
                  f"The law's non-dominated settings on the same {lf['n_scenarios']} roads, interpolated at each "
                  f"controller's tyre load: `+` = less a_w than that front at the controller's tyre load. "
                  "Same plane, bootstrap and clamping as the passive front; the grid's envelope on this split "
                  "favours the law.", "",
                  "| controller | signals | a_w gain at equal tyre load [pts] | tyre load [%] | compared settings "
                  "| flags |", "|---|---|---:|---:|---|---|"]
        for c in result.controllers:
            a = lf["gains"][c]["aw_gain_pts"]
            cmp = a["compared"]
            near = " / ".join(dict.fromkeys(cmp["settings"]))
            cell, flag = _ci(a), "beyond the front's end" if cmp["clamped"] else ""
            if c.startswith(LEARNED_PREFIXES) and a.get("excludes_zero") and a["ci_lo"] > 0:
                cell = f"**{cell}**"
            lines.append(f"| {_label(result, c)} | {result.signals[c]['signal_class']} | {cell} "
                         f"| {lf['gains'][c]['tyre_pct']['mean']:.1f} | {near} "
                         f"| {flag} |")
        pts = ", ".join(f"{n} ({x:.1f}, {y:.1f})" for n, x, y in
                        zip(lf["front"], lf["front_aw_pct"], lf["front_tyre_pct"]))
        lines += ["", f"Front of {law} on {split} (setting (a_w %, tyre load %) of passive_nominal): {pts}.", ""]
    return lines


def _law_grid(settings: Mapping[str, Mapping[str, Any]]) -> str:
    """The levels of each swept gain, from the settings' descriptions: ``gain x f1/f2`` for factors of
    the tuned value, ``gain = v1/v2`` for values."""
    levels: dict[tuple[str, str], list[float]] = {}
    for d in settings.values():
        for kind in ("factors", "values"):
            for g, v in d.get(kind, {}).items():
                if v not in levels.setdefault((g, kind), []):
                    levels[(g, kind)].append(v)
    return ", ".join(f"{g} {'x' if kind == 'factors' else '='} {'/'.join(f'{v:g}' for v in vs)}"
                     for (g, kind), vs in levels.items())


def class_table(result: Any, split: str) -> list[str]:
    per = result.class_gains.get(split, {})
    if not per:
        return []
    classes = list(per)
    lines = [f"### {split}: a_w gain at equal tyre load per ISO class [pts] (front of each class's roads)", "",
             "| controller | " + " | ".join(f"class {k} ({per[k][result.controllers[0]]['n']} roads)"
                                         for k in classes) + " |",
             "|---|" + "---:|" * len(classes)]
    for c in result.controllers:
        lines.append(f"| {_label(result, c)} | " + " | ".join(_ci(per[k][c]["aw_gain_pts"]) for k in classes) + " |")
    lines.append("")
    return lines


def reference_table(result: Any, split: str) -> list[str]:
    vs = result.vs_reference[split]
    agg = result.aggregates[split]
    n = next(iter(agg.values()))["n_scenarios"]
    cols = [("wk_rms_mps2", "a_w r.m.s."), ("tyre_load_rms_rel", "tyre load r.m.s."), ("vdv_mps175", "VDV"),
            ("travel_peak_m", "peak travel"), ("tyre_load_peak_rel", "tyre load peak")]
    lines = [f"### {split}: change vs `{REFERENCE}` (secondary; all {n} scenarios, ISO and events) [%]", "",
             "Mean of the per-scenario change relative to passive_nominal on the same road [95 % CI, BCa]; "
             "lower is better. passive_nominal is not on the passive front: these columns overstate every gain.", "",
             "| controller | signals | a_w r.m.s. [m/s²] | " + " | ".join(f"{label} [%]" for _, label in cols)
             + " | bump-stop contacts |",
             "|---|---|---:|" + "---:|" * len(cols) + "---:|"]
    for c in result.controllers:
        cells = [_ci(vs[c][k]) for k, _ in cols]
        lines.append(f"| {_label(result, c)} | {result.signals[c]['signal_class']} | {agg[c]['mean']['wk_rms_mps2']:.3f} | "
                     + " | ".join(cells) + f" | {agg[c]['mean']['bump_stop_contacts_count']:.2f} |")
    lines.append("")
    return lines


def summary_markdown(result: Any) -> str:
    """Markdown: per split (test first), the front-relative table, per-class gains, the vs-nominal table."""
    n_set = len(result.front_settings)
    lines = [f"# Controller benchmark: suite `{result.suite.name}`", "",
             f"{len(result.controllers)} controllers x {len(result.scenarios)} scenarios, {result.env['fidelity']} "
             f"fidelity, vehicle `{result.env['vehicle']}`, damper `{result.env['damper']}`; passive front of "
             f"{n_set + 1 if n_set else 0} fixed settings; {result.elapsed_s:.1f} s on {result.workers} worker(s) "
             f"({result.engine}).", ""]
    if result.front_note:
        lines += [f"Note: {result.front_note}.", ""]
    order = [s for s in ("test", "validation", "tuning") if s in result.aggregates]
    if result.front_gains:
        lines += [FRONT_LEGEND, ""]
    for split in order:
        if split in result.front_gains:
            lines += front_sections(result, split)
        lines += reference_table(result, split)
        if split in result.front:
            fr = result.front[split]
            pts = ", ".join(f"{n} ({x:.1f}, {y:.1f})" for n, x, y in
                            zip(fr["front"], fr["front_aw_pct"], fr["front_tyre_pct"]))
            lines += [f"Passive front on {split} (setting (a_w %, tyre load %) of passive_nominal): {pts}.", ""]
    if any(result.failures.values()):
        lines += ["## Failed episodes", ""]
        for c, per in result.failures.items():
            for s, msg in per.items():
                lines.append(f"- {c} on {s}: {msg}")
        lines.append("")
    return "\n".join(lines)


def write_results(result: Any, out_dir: str | Path, extra_files: Mapping[str, str] | None = None) -> list[Path]:
    """Write results.json, results.csv, summary.md, traces.npz, the PNG plots and ``extra_files``
    (file name -> text) into ``out_dir``; return the paths.

    The directory is written in a temporary directory beside it and then replaces ``out_dir``
    whole (:func:`shockenv._output.replace_dir`): an interrupted write leaves the previous
    results as they were, no stale file of an earlier run stays, and a second run writing the
    same directory at the same time is refused (``OutputBusy``).
    """
    from shockenv import _output

    final = Path(out_dir)
    with _output.replace_dir(final) as tmp:
        written = _write_into(result, tmp, extra_files or {})
    return [final / p.relative_to(tmp) for p in written]


def _write_into(result: Any, out: Path, extra_files: Mapping[str, str]) -> list[Path]:
    from . import plots

    written: list[Path] = []
    path = out / "results.json"
    path.write_text(json.dumps(result.to_dict(), indent=1, allow_nan=False) + "\n", encoding="utf-8")
    written.append(path)

    path = out / "results.csv"
    table = rows(result)
    with path.open("w", newline="", encoding="utf-8") as fh:
        writer = csv.DictWriter(fh, fieldnames=list(table[0]))
        writer.writeheader()
        for row in table:
            writer.writerow({k: (f"{v:.10g}" if isinstance(v, float) else v) for k, v in row.items()})
    written.append(path)

    path = out / "summary.md"
    path.write_text(result.summary_markdown(), encoding="utf-8")
    written.append(path)

    if result.traces:
        arrays = {f"{s}/{c}/{k}": v for s, per in result.traces.items() for c, tr in per.items() for k, v in tr.items()}
        path = out / "traces.npz"
        np.savez_compressed(path, **arrays)
        written.append(path)

    split = result.report_split()
    for sp in result.front:
        written.append(plots.plot_pareto(result, out / f"pareto_{sp}.png", sp))
    if split in result.class_gains and result.class_gains[split]:
        written.append(plots.plot_class_gains(result, out / f"gains_by_class_{split}.png", split))
    written.append(plots.plot_bars(result, out / f"bars_{split}.png", split))
    for sc in result.scenarios:
        if sc.kind == "swept_sine" and sc.name in result.transmissibility:
            written.append(plots.plot_transmissibility(result, sc.name, out / f"transmissibility_{sc.name}.png"))
        if sc.kind == "speed_hump" and sc.name in result.traces:
            written.append(plots.plot_hump(result, sc.name, out / f"hump_{sc.name}.png"))
    for name, text in extra_files.items():
        if Path(name).name != name or name.startswith("."):
            raise ValueError(f"extra_files: {name!r} must be a plain file name")
        path = out / name
        path.write_text(text, encoding="utf-8")
        written.append(path)
    return written
