"""Outputs of ``shockenv fit``: the fitted parameter set with its provenance, tables and plots,
written into one directory that appears whole or not at all (``shockenv._output.replace_dir``).

Files in ``--out``:

* ``<name>.yaml``: the fitted ``DamperParams`` (loadable by ``load_config``, ``--config``, or
  ``damper=<path>``); ``source`` says what it was fitted to and how well, and a header comment
  lists each fitted value with its 95 % interval;
* ``summary.md``: the per-record NRMSE before and after, the parameter table, warnings;
* ``records.csv``, ``parameters.csv``, ``correlation.csv``, ``fit.json`` (everything);
* ``plots/<record>_force_velocity.png``, ``plots/<record>_force_displacement.png``: data,
  initial and fitted model overlaid.
"""

from __future__ import annotations

import csv
import json
from dataclasses import asdict, replace
from pathlib import Path

import numpy as np
import yaml

from .. import _output
from ..config import to_mapping
from .engine import FitResult, counted_samples

__all__ = ["format_tables", "provenance", "write_outputs"]


def provenance(result: FitResult) -> str:
    files = ", ".join(Path(r.source).name for r in result.records)
    scores = ", ".join(f"{r.name} {100 * r.nrmse_after:.2f} %" for r in result.records)
    keys = ", ".join(e.key for e in result.estimates)
    return (f"shockenv fit: {keys} fitted to {files} (force NRMSE {scores}; {result.spec.fidelity} fidelity); "
            f"other values from {result.spec.base}" + (f" with {', '.join(result.spec.fixed)}" if result.spec.fixed
                                                       else ""))


def format_tables(result: FitResult) -> str:
    """The per-record and per-parameter tables (Markdown)."""
    lines = ["| record | samples | cycles | f [Hz] | v max [m/s] | noise [N] | tare [N] | NRMSE before | "
             "NRMSE after | RMS after [N] |", "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for r in result.records:
        lines.append(f"| {r.name} | {r.samples} | {r.cycles} | {r.frequency_hz:.3g} | {r.v_max_mps:.3f} | "
                     f"{r.noise_n:.2f} | {r.tare_n:+.2f} | {100 * r.nrmse_before:.2f} % | {100 * r.nrmse_after:.2f} % "
                     f"| {r.rms_after_n:.2f} |")
    lines += ["", "| parameter | initial | fitted | 95 % interval | identifiable | note |",
              "|---|---:|---:|---|---|---|"]
    for e in result.estimates:
        lines.append(f"| {e.key} | {e.initial:.4g} | {e.value:.4g} | [{e.ci95[0]:.4g}, {e.ci95[1]:.4g}] | "
                     f"{'yes' if e.identifiable else 'no'} | {e.note} |")
    return "\n".join(lines)


def _plots(result: FitResult, folder: Path) -> list[str]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    folder.mkdir()
    names = []
    for rec, before, after in zip(result.prepared, result.model_before, result.model_after):
        m = counted_samples(rec, result.spec.warmup_cycles)
        for kind, xdata, xlabel in (("force_velocity", rec.v_mps, "stroke rate v [m/s] (> 0 extension)"),
                                    ("force_displacement", rec.x_m * 1e3, "stroke x [mm] (> 0 extension)")):
            fig, ax = plt.subplots(figsize=(6.4, 4.6))
            ax.plot(xdata[m], rec.force_n[m], ".", ms=2, color="0.45", label="measured")
            ax.plot(xdata[m], before[m], "-", lw=1.0, color="tab:orange", alpha=0.8, label="initial model")
            ax.plot(xdata[m], after[m], "-", lw=1.3, color="tab:blue", label="fitted model")
            ax.set_xlabel(xlabel)
            ax.set_ylabel("rig force [N] (> 0 tension)")
            fit = next(r for r in result.records if r.name == rec.name)
            ax.set_title(f"{rec.name}: NRMSE {100 * fit.nrmse_before:.2f} % -> {100 * fit.nrmse_after:.2f} %")
            ax.grid(True, alpha=0.3)
            ax.legend(loc="best", fontsize=8)
            fig.tight_layout()
            name = f"{rec.name}_{kind}.png"
            fig.savefig(folder / name, dpi=110)
            plt.close(fig)
            names.append(f"plots/{name}")
    return names


def write_outputs(result: FitResult, out: str | Path) -> list[str]:
    """Write every output file into ``out`` (replaced whole); returns the files' relative names."""
    spec = result.spec
    params = replace(result.params, name=spec.name, source=provenance(result))
    header = ["# Damper parameters fitted by `shockenv fit` (SI units).", f"# {params.source}",
              "# fitted values (95 % interval from the Jacobian):"]
    header += [f"#   {e.key}: {e.value:.6g} [{e.ci95[0]:.4g}, {e.ci95[1]:.4g}]"
               + ("" if e.identifiable else f"  NOT IDENTIFIABLE ({e.note})") for e in result.estimates]
    header += [f"#   record {r.name} ({Path(r.source).name}): NRMSE {100 * r.nrmse_before:.2f} % -> "
               f"{100 * r.nrmse_after:.2f} %, tare {r.tare_n:+.2f} N" for r in result.records]
    files = []
    with _output.replace_dir(out) as tmp:
        yaml_name = f"{spec.name}.yaml"
        (tmp / yaml_name).write_text("\n".join(header) + "\n" + yaml.safe_dump(to_mapping(params), sort_keys=False),
                                     encoding="utf-8")
        with (tmp / "records.csv").open("w", newline="") as fh:
            rows = [asdict(r) for r in result.records]
            w = csv.DictWriter(fh, fieldnames=list(rows[0]))
            w.writeheader()
            w.writerows(rows)
        with (tmp / "parameters.csv").open("w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(["key", "transform", "initial", "value", "sd_transformed", "ci95_low", "ci95_high",
                        "bound_low", "bound_high", "on_bound", "identifiable", "note"])
            for e in result.estimates:
                w.writerow([e.key, e.transform, f"{e.initial:.9g}", f"{e.value:.9g}", f"{e.sd_transformed:.6g}",
                            f"{e.ci95[0]:.9g}", f"{e.ci95[1]:.9g}", e.bounds[0], e.bounds[1], e.on_bound,
                            e.identifiable, e.note])
        with (tmp / "correlation.csv").open("w", newline="") as fh:
            w = csv.writer(fh)
            keys = [e.key for e in result.estimates]
            w.writerow(["", *keys])
            for k, row in zip(keys, result.correlation):
                w.writerow([k, *(f"{c:.4f}" for c in row)])
        plots = _plots(result, tmp / "plots")
        summary = [f"# shockenv fit: {spec.name}", "", f"Fitted to {len(result.records)} record(s) in "
                   f"{result.wall_clock_s:.1f} s ({spec.solver.starts} start(s), {spec.solver.loss} loss, "
                   f"{spec.fidelity} fidelity). Parameter set: `{yaml_name}`.", "", format_tables(result), ""]
        if result.warnings:
            summary += ["## Warnings", "", *(f"- {w_}" for w_ in result.warnings), ""]
        summary += ["## Starts", "", "| start | cost | nfev | status |", "|---:|---:|---:|---|"]
        summary += [f"| {s['start']} | {s['cost']:.6g} | {s['nfev']} | {s['message']} |" for s in result.starts]
        summary += ["", "## Plots", "", *(f"- `{p}`" for p in plots), ""]
        (tmp / "summary.md").write_text("\n".join(summary), encoding="utf-8")
        (tmp / "fit.json").write_text(json.dumps({
            "name": spec.name, "source": params.source, "wall_clock_s": result.wall_clock_s,
            "records": [asdict(r) for r in result.records],
            "parameters": [asdict(e) for e in result.estimates],
            "correlation": np.asarray(result.correlation).tolist(), "starts": result.starts,
            "warnings": result.warnings}, indent=1), encoding="utf-8")
        files = [yaml_name, "summary.md", "records.csv", "parameters.csv", "correlation.csv", "fit.json", *plots]
    return files
