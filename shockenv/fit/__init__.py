"""Identify damper parameters from data: a data-sheet table (``steady``) or dyno records
(``shockenv fit``).

* ``io``: CSV records with a column mapping, units and sign conventions, checked;
* ``preprocess``: zero-phase low-pass, differentiation, whole cycles, noise estimate;
* ``spec``: the YAML fit spec (strict, frozen dataclasses);
* ``engine``: the joint, robust, multi-start fit with the model driven by the measured motion,
  uncertainty and identifiability from the Jacobian;
* ``report``: the fitted parameter YAML with provenance, tables and overlay plots;
* ``synthetic``: records simulated from known parameters (round trip, the shipped example).

``run_spec(path, out)`` is what ``shockenv fit SPEC.yaml --out DIR`` does.
"""

from __future__ import annotations

from pathlib import Path

__all__ = ["load_records", "run_spec"]


def load_records(spec) -> list:
    """Read and prepare every record of ``spec`` (``preprocess.Prepared``), in spec order."""
    from .io import read_record
    from .preprocess import prepare

    out = []
    for rec in spec.records:
        raw = read_record(spec.path(rec.file), spec.record_format(rec), name=rec.name)
        temperature = None
        if spec.temperature_from_records:
            temperature = rec.temperature_c if rec.temperature_c is not None else "record"
        out.append(prepare(raw, cutoff_hz=rec.cutoff_hz, max_cycles=rec.max_cycles, temperature=temperature))
    names = [p.name for p in out]
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        from ..config import ConfigError

        raise ConfigError(f"records: name(s) {dup} used twice; give each record a distinct name")
    return out


def run_spec(path: str | Path, out: str | Path, *, progress: bool = True, workers: int | None = None):
    """Load the spec, fit, write the outputs into ``out``; return ``(FitResult, files)``."""
    from dataclasses import replace

    from .engine import fit
    from .report import write_outputs
    from .spec import load_spec

    spec = load_spec(path)
    if workers is not None:
        spec = replace(spec, solver=replace(spec.solver, workers=workers))
    records = load_records(spec)
    result = fit(spec, records, progress=progress)
    return result, write_outputs(result, out)
