"""The ``shockenv`` command line.

Each subcommand is one ``_add_<name>(subparsers)`` function that builds its subparser and
registers a handler ``handler(args) -> exit code`` with ``set_defaults(func=...)``; add new
ones to ``SUBCOMMANDS``. Heavy modules (numba kernels, matplotlib) are imported inside the
handlers, so ``shockenv --help`` stays fast.

Exit codes: 0 success, 1 a run failed (e.g. a solver error), 2 bad usage (a bad argument,
config key or value, a missing or corrupt input file, an output that cannot be written or is in
use by another run), 130 interrupted. Usage errors are one line on stderr, no traceback, and
are found before any run starts. Outputs are written beside their targets and renamed into
place at the end (``shockenv._output``): an interrupted run leaves the previous files intact.

>>> main(["dyno", "--freq", "-1"])  # doctest: +SKIP
shockenv dyno: error: argument --freq: must be a finite number > 0, got '-1'
2
"""

from __future__ import annotations

import argparse
import itertools
import math
import os
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, NoReturn

from .config import ConfigError

if TYPE_CHECKING:
    from .damper import DamperParams
    from .rig import RigResult, SineStroke

__all__ = ["SUBCOMMANDS", "UsageError", "build_parser", "format_error", "format_summary", "main", "run_command",
           "summarize_run"]

PROG = "shockenv"
Handler = Callable[[argparse.Namespace], int]


class UsageError(Exception):
    """A bad command line: its message is printed as one line and the exit code is 2."""


class _Parser(argparse.ArgumentParser):
    """``ArgumentParser`` that raises :class:`UsageError` instead of printing usage and exiting."""

    def error(self, message: str) -> NoReturn:
        raise UsageError(f"{self.prog}: error: {message}")


# --------------------------------------------------------------------------- argument types
def _positive_float(text: str) -> float:
    """argparse type: a finite float > 0."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not (math.isfinite(value) and value > 0):
        raise argparse.ArgumentTypeError(f"must be a finite number > 0, got {text!r}")
    return value


def _output_path(text: str) -> Path:
    """argparse type: a file path whose directory exists and is writable (checked before any run starts)."""
    from ._output import OutputError, check_file_target

    try:
        return check_file_target(text, "file")
    except OutputError as exc:
        raise argparse.ArgumentTypeError(str(exc).removeprefix("file: ")) from None


def _output_dir(text: str) -> Path:
    """argparse type: an output directory that can be created or replaced (checked before any run starts)."""
    from ._output import OutputError, check_dir_target

    try:
        return check_dir_target(text, "dir")
    except OutputError as exc:
        raise argparse.ArgumentTypeError(str(exc).removeprefix("dir: ")) from None


def _positive_int(text: str) -> int:
    """argparse type: an integer >= 1."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be an integer >= 1, got {text!r}")
    return value


class _RunFailed(Exception):
    """A run failed (exit code 1) after its message was printed; nothing is written."""


# --------------------------------------------------------------------------- dyno
@dataclass(frozen=True)
class _Case:
    """One dyno case: the stroke and its file-name suffix."""

    stroke: SineStroke
    suffix: str


def _add_dyno(subparsers: argparse._SubParsersAction) -> None:
    """Register ``shockenv dyno``."""
    p = subparsers.add_parser(
        "dyno", help="stroke the damper on a virtual test rig; write CSV, plot and a summary",
        description="Stroke the damper sinusoidally from rest at mid-stroke (rod held, tube stroked, "
                    "thesis Sect. 3.2), write every recorded quantity to CSV, plot the run and print a "
                    "summary. Several --vmax/--xmax and --freq values run every combination (one CSV "
                    "per case, one overlay plot). Signs: x, v > 0 in extension; force > 0 in tension.",
        epilog="example: shockenv dyno --vmax 0.5 --freq 1 5 10 --config configs/damper/variants/gas_5bar.yaml")
    size = p.add_mutually_exclusive_group()
    size.add_argument("--vmax", type=_positive_float, nargs="+", metavar="V",
                      help="peak stroke velocity [m/s] (default 0.1)")
    size.add_argument("--xmax", type=_positive_float, nargs="+", metavar="X",
                      help="stroke amplitude [m]; the stroke spans 2X from rest (peak velocity 2 pi f X)")
    p.add_argument("--freq", type=_positive_float, nargs="+", default=None, metavar="F",
                   help="stroke frequency [Hz] (default 5)")
    p.add_argument("--cycles", type=_positive_float, default=1.0, metavar="N",
                   help="number of cycles, fractions allowed (default 1)")
    p.add_argument("--start", choices=("compression", "extension"), default="compression",
                   help="direction of the first half-cycle (default compression)")
    p.add_argument("--fidelity", choices=("full", "reduced"), default="full",
                   help="damper model: 8-state full or 4-state reduced (default full)")
    p.add_argument("--solver", choices=("fast", "reference"), default="fast",
                   help="fast: compiled error-controlled ROS2; reference: scipy Radau, slow (default fast)")
    p.add_argument("--dt", type=_positive_float, default=None, metavar="DT",
                   help="output spacing [s]; the fast solver's error-controlled steps land on it (default 2e-4)")
    p.add_argument("--config", type=Path, default=None, metavar="PATH",
                   help="damper parameter YAML (default: the built-in thesis_monotube set)")
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                   help="override a damper parameter, e.g. gas.pressure_pa=5e5 (repeatable)")
    p.add_argument("--csv", type=_output_path, default=Path("dyno.csv"), metavar="OUT.csv",
                   help="CSV to write; with several cases one per case, suffixed (default dyno.csv)")
    p.add_argument("--plot", type=_output_path, default=Path("dyno.png"), metavar="OUT.png",
                   help="PNG to write; with several cases one overlay plot (default dyno.png)")
    p.add_argument("--motion", type=Path, default=None, metavar="MOTION.csv",
                   help="drive the rig with a measured motion instead of a sine (a dyno record's time and "
                        "displacement columns, low-passed; the damper starts at rest at its first position)")
    p.add_argument("--motion-format", type=Path, default=None, metavar="FORMAT.yaml",
                   help="the motion file's columns, units and signs (the 'format' mapping of a fit spec; "
                        "default: columns time [s] and displacement [m], extension positive)")
    p.add_argument("--motion-cutoff", type=_positive_float, default=None, metavar="HZ",
                   help="zero-phase low-pass of the measured displacement [Hz] (default 12 x its stroke "
                        "frequency)")
    p.add_argument("--quiet", action="store_true", help="print nothing on success")
    p.set_defaults(func=_run_dyno)


def _dyno_params(args: argparse.Namespace) -> DamperParams:
    """The damper parameters from ``--config`` and ``--set``; ``UsageError`` names the culprit."""
    from .config import apply_overrides, load_config
    from .damper import DamperParams

    if args.config is None:
        params = DamperParams()
    else:
        try:
            params = load_config(DamperParams, args.config)
        except ConfigError as exc:
            raise UsageError(f"argument --config: {exc}") from None
    if args.overrides:
        try:  # all at once: constraints between fields are checked on the final set
            params = apply_overrides(params, args.overrides)
        except ConfigError as exc:
            raise UsageError(f"argument --set: {exc}") from None
    return params


def _dyno_cases(args: argparse.Namespace) -> list[_Case]:
    """The product of amplitudes (velocity or displacement) and frequencies, in command-line order;
    or the one measured motion of ``--motion``."""
    from .rig import SineStroke

    if args.motion is not None:
        return [_Case(_dyno_motion(args), "")]

    by_amplitude = args.xmax is not None
    sizes = args.xmax if by_amplitude else (args.vmax or [0.1])
    cases: list[_Case] = []
    seen: set[str] = set()
    for size, freq in itertools.product(sizes, args.freq or [5.0]):
        kwargs = {"amplitude_m": size} if by_amplitude else {"peak_velocity_mps": size}
        try:
            stroke = SineStroke(freq, cycles=args.cycles, start=args.start, **kwargs)
        except ValueError as exc:
            raise UsageError(f"stroke: {exc}") from None
        suffix = (f"_{size * 1e3:.4g}mm" if by_amplitude else f"_{size * 1e3:.4g}mmps") + f"_{freq:.4g}Hz"
        unique, k = suffix, 2
        while unique in seen:  # the same case given twice
            unique, k = f"{suffix}_{k}", k + 1
        seen.add(unique)
        cases.append(_Case(stroke, unique))
    return cases


def _dyno_motion(args: argparse.Namespace):
    """The ``MeasuredStroke`` of ``--motion`` (``--motion-format``, ``--motion-cutoff``)."""
    from .config import from_mapping, load_yaml_file
    from .fit.io import RecordError, RecordFormat, read_record
    from .fit.preprocess import prepare_motion

    given = [flag for flag, value in (("--vmax", args.vmax), ("--xmax", args.xmax), ("--freq", args.freq))
             if value is not None]
    if given:
        raise UsageError(f"argument --motion: not allowed with {', '.join(given)} (the motion is measured)")
    fmt = RecordFormat()
    if args.motion_format is not None:
        try:
            fmt = from_mapping(RecordFormat, load_yaml_file(args.motion_format))
        except ConfigError as exc:
            raise UsageError(f"argument --motion-format: {exc}") from None
    try:
        rec = read_record(args.motion, fmt, need_force=False)
        if rec.x_m is None:
            from .rig import MeasuredStroke

            x = MeasuredStroke.from_velocity(rec.t_s, rec.v_mps).x_m
        else:
            x = rec.x_m
        return prepare_motion(rec.t_s, x, cutoff_hz=args.motion_cutoff, label=f"{args.motion.name} (measured)")
    except (RecordError, ValueError) as exc:
        raise UsageError(f"argument --motion: {exc}") from None


def _flags(rebound: bool, compression: bool, names: tuple[str, str]) -> str:
    """Which of the two flags are set, e.g. ``"reb+comp"``, or ``"no"``."""
    both = [n for n, on in zip(names, (rebound, compression)) if on]
    return "+".join(both) if both else "no"


def summarize_run(result: RigResult) -> dict[str, float | str]:
    """Headline numbers of a rig run, as printed by ``shockenv dyno``.

    Parameters
    ----------
    result : shockenv.rig.RigResult
        The run.

    Returns
    -------
    dict
        ``case``; ``force_rest_n`` (first sample of the rig force), ``force_max_n`` (peak
        tension), ``force_min_n`` (peak compression) [N]; ``p_r_max_mpa``, ``p_h_max_mpa``,
        ``p_r_min_mpa`` [MPa, absolute]; ``cavitation`` (``"rod"``, ``"head"``, ``"rod+head"``
        or ``"no"``: a chamber's cavity volume was ever > 0); ``blow_off`` (``"reb"``,
        ``"comp"``, ``"reb+comp"`` or ``"no"``: a blow-off valve ever opened);
        ``energy_residual`` (energy-balance residual over the run relative to the dissipation).
    """
    force = result.column("force_rig")
    p_r, p_h = result.column("p_r"), result.column("p_h")
    return {
        "case": str(getattr(result.stroke, "label", "rig run")),
        "force_rest_n": float(force[0]),
        "force_max_n": float(force.max()),
        "force_min_n": float(force.min()),
        "p_r_max_mpa": float(p_r.max()) * 1e-6,
        "p_h_max_mpa": float(p_h.max()) * 1e-6,
        "p_r_min_mpa": float(p_r.min()) * 1e-6,
        "cavitation": _flags(bool((result.column("cavity_r") > 0).any()),
                             bool((result.column("cavity_h") > 0).any()), ("rod", "head")),
        "blow_off": _flags(bool((result.column("blowoff_open_r") > 0.5).any()),
                           bool((result.column("blowoff_open_c") > 0.5).any()), ("reb", "comp")),
        "energy_residual": result.energy_balance().relative_residual,
    }


#: fewer fast-solver steps per stroke cycle than this triggers a note
_MIN_STEPS_PER_CYCLE = 200

#: summary table: (key, header line 1, header line 2, cell format)
_TABLE = (
    ("force_rest_n", "F rest", "[N]", "{:.1f}"),
    ("force_max_n", "F max", "tens. [N]", "{:.1f}"),
    ("force_min_n", "F min", "comp. [N]", "{:.1f}"),
    ("p_r_max_mpa", "p_r max", "[MPa]", "{:.3f}"),
    ("p_h_max_mpa", "p_h max", "[MPa]", "{:.3f}"),
    ("p_r_min_mpa", "p_r min", "[MPa]", "{:.3f}"),
    ("cavitation", "cavit-", "ation", "{}"),
    ("blow_off", "blow-off", "opened", "{}"),
    ("energy_residual", "energy", "resid.", "{:.1e}"),
)


def format_summary(rows: Sequence[dict[str, float | str]]) -> str:
    """Rows of :func:`summarize_run` as a fixed-width text table."""
    head1 = ["case", *(h1 for _, h1, _, _ in _TABLE)]
    head2 = ["", *(h2 for _, _, h2, _ in _TABLE)]
    body = [[str(r["case"]), *(fmt.format(r[key]) for key, _, _, fmt in _TABLE)] for r in rows]
    widths = [max(len(line[i]) for line in (head1, head2, *body)) for i in range(len(head1))]

    def line(cells: list[str]) -> str:
        return "  ".join([cells[0].ljust(widths[0]), *(c.rjust(w) for c, w in zip(cells[1:], widths[1:]))])

    return "\n".join(line(cells).rstrip() for cells in (head1, head2, *body))


def _run_dyno(args: argparse.Namespace) -> int:
    """Handler of ``shockenv dyno``."""
    params = _dyno_params(args)
    cases = _dyno_cases(args)

    from . import _output
    from .damper import Damper
    from .plotting import plot_rig, plot_sweep
    from .rig import DEFAULT_STEP_S, run_rig
    from .solvers import SolverError

    def say(text: str) -> None:
        if not args.quiet:
            print(text, flush=True)

    damper = Damper(params, fidelity=args.fidelity)
    dt = args.dt if args.dt is not None else DEFAULT_STEP_S[args.fidelity]
    steps = min(1.0 / (case.stroke.frequency_hz * dt) for case in cases)
    if steps < _MIN_STEPS_PER_CYCLE and not args.quiet:  # e.g. 75 Hz at 2e-4 s: peak force ~3 % low
        print(f"{PROG} dyno: note: only {steps:.0f} steps per cycle at dt = {dt:g} s; "
              f"a smaller --dt gives more accurate peaks", file=sys.stderr)
    say(f"damper {params.name} ({args.fidelity} fidelity, {args.solver} solver); "
        f"{len(cases)} case{'s' if len(cases) > 1 else ''}")
    csvs = ([args.csv] if len(cases) == 1 else
            [args.csv.with_name(f"{args.csv.stem}{case.suffix}{args.csv.suffix}") for case in cases])
    written = [*csvs, args.plot]
    results: list[RigResult] = []
    try:  # every file is locked from the start and appears at the end, all together or none
        with _output.replace_files(written, "dyno") as temps:
            for i, case in enumerate(cases, 1):
                started = time.perf_counter()
                try:
                    result = run_rig(damper, case.stroke, solver=args.solver, dt_s=args.dt)
                except SolverError as exc:
                    print(f"{PROG} dyno: case {case.stroke.label}: solver failed: {exc}", file=sys.stderr)
                    raise _RunFailed from None
                results.append(result)
                say(f"[{i}/{len(cases)}] {case.stroke.label}: {result.t_s.size} samples, "
                    f"{time.perf_counter() - started:.2f} s")
            for result, tmp in zip(results, temps):
                result.to_csv(tmp)
            if len(results) == 1:
                plot_rig(results[0], temps[-1])
            else:
                plot_sweep(results, temps[-1])
    except _RunFailed:
        return 1

    say("")
    say(format_summary([summarize_run(r) for r in results]))
    say("")
    for path in written:
        say(f"wrote {path}")
    return 0


# --------------------------------------------------------------------------- fit
def _add_fit(subparsers: argparse._SubParsersAction) -> None:
    """Register ``shockenv fit`` (see ``shockenv.fit``)."""
    p = subparsers.add_parser(
        "fit", help="identify damper parameters from dyno records; write the parameter set, tables and plots",
        description="Fit the damper model to one or more dyno records (CSV) as a fit spec describes them: "
                    "columns, units and sign conventions, the parameters to fit (dotted keys, bounds, "
                    "log/linear) and the known facts. The model is driven by each record's measured motion; "
                    "shared physics, a tare per record; multi-start robust least squares. Writes "
                    "<name>.yaml (with provenance), summary.md, records.csv, parameters.csv, correlation.csv, "
                    "fit.json and force-velocity / force-displacement overlay plots into --out.",
        epilog="example: shockenv fit --example --out fit_example")
    p.add_argument("spec", nargs="?", type=Path, default=None, metavar="SPEC.yaml", help="the fit spec")
    p.add_argument("--example", action="store_true",
                   help="fit the shipped synthetic example (shockenv/configs/fit/example/spec.yaml)")
    p.add_argument("--out", type=_output_dir, required=True, metavar="DIR",
                   help="output directory (created, or replaced whole if written by shockenv)")
    p.add_argument("--workers", type=_positive_int, default=None, metavar="N",
                   help="processes for the simulations (default: the spec's solver.workers)")
    p.add_argument("--quiet", action="store_true", help="print nothing on success (no progress bar)")
    p.set_defaults(func=_run_fit)


def _run_fit(args: argparse.Namespace) -> int:
    """Handler of ``shockenv fit``."""
    from . import _output
    from .fit import load_records
    from .fit.io import RecordError
    from .fit.spec import load_spec

    if args.example == (args.spec is not None):
        raise UsageError("shockenv fit: error: give a SPEC.yaml or --example (one of them)")
    if args.example:
        from .resources import config_dir

        path = config_dir("fit") / "example" / "spec.yaml"
    else:
        path = args.spec
        if not path.is_file():
            raise UsageError(f"argument SPEC.yaml: no such file: {path}")
    try:
        spec = load_spec(path)
        if args.workers is not None:
            from dataclasses import replace

            spec = replace(spec, solver=replace(spec.solver, workers=args.workers))
        spec.base_params()
        records = load_records(spec)
    except (ConfigError, RecordError, FileNotFoundError) as exc:
        raise UsageError(f"shockenv fit: {path}: {exc}") from None

    import warnings

    from .fit.engine import fit
    from .fit.report import format_tables, write_outputs

    def say(text: str) -> None:
        if not args.quiet:
            print(text, flush=True)

    say(f"fitting {len(spec.parameters)} parameter(s) of {spec.base} to {len(records)} record(s) "
        f"({spec.fidelity} fidelity, {spec.solver.starts} start(s), {spec.solver.workers} worker(s))")
    with _output.lock(args.out, "--out"), warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # the fit's warnings are printed below
        try:
            result = fit(spec, records, progress=not args.quiet)
        except ValueError as exc:
            print(f"{PROG} fit: {exc}", file=sys.stderr)
            return 1
        files = write_outputs(result, args.out)
    say("")
    say(format_tables(result))
    for text in result.warnings:
        print(f"{PROG} fit: warning: {text}", file=sys.stderr)
    say("")
    say(f"fit took {result.wall_clock_s:.1f} s")
    for name in files:
        say(f"wrote {Path(args.out) / name}")
    return 0


# --------------------------------------------------------------------------- benchmark

def _wrap(text: str) -> str:
    """A paragraph wrapped for a RawDescriptionHelpFormatter description."""
    import textwrap

    return textwrap.fill(text, 100)


def _add_benchmark(subparsers: argparse._SubParsersAction) -> None:
    """Register ``shockenv benchmark``."""
    p = subparsers.add_parser(
        "benchmark", help="benchmark controllers against the passive Pareto front on a seeded suite; tables, plots",
        description=_wrap("Run every controller on every scenario of a fixed, seeded suite (ISO 8608 roads, speed "
                    "humps, potholes, steps, swept sines), sweep fixed passive valve settings on the ISO roads "
                    "for the passive Pareto front (cached), and report each controller's a_w gain at equal tyre "
                    "load and tyre-load gain at equal a_w vs that front, its travel, and its changes vs "
                    "passive_nominal, with 95 % bootstrap intervals over the roads, per split (tuning, "
                    "validation, test; report test only). Writes results.json, results.csv, summary.md, "
                    "traces.npz and plots (Pareto plane, per-class gains, bars, transmissibility, hump traces) "
                    "to --out. Gains come from configs/agents/<name>.yaml where that file exists. "
                    "See docs/benchmark.md."),
        epilog="examples: shockenv benchmark  (quick suite, ~2 min on 2 cores)\n"
               "  shockenv benchmark --suite full --split test\n"
               "  shockenv benchmark --controller my_pkg.my_module:MyController --gains my_gains.yaml\n"
               "  shockenv benchmark --controllers skyhook hybrid --suite ci --fidelity reduced --engine ray",
        formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--controllers", nargs="+", default=None, metavar="NAME",
                   help="controllers to run: names, or import paths package.module:Attribute (default: the "
                        "baselines; passive_nominal, the reference, is always run)")
    p.add_argument("--controller", action="append", default=[], metavar="MODULE:ATTR",
                   help="a controller of your own by import path (a class or factory called with --gains, or an "
                        "instance), added to the line-up; repeatable. The current directory is importable.")
    p.add_argument("--gains", action="append", default=[], metavar="YAML",
                   help="keyword arguments of the --controller at the same position (a YAML mapping); repeatable")
    p.add_argument("--suite", default="quick", metavar="quick|full|ci|PATH",
                   help="suite name in configs/benchmark/ or a suite YAML (default quick; full: paper-grade)")
    p.add_argument("--split", choices=("tuning", "validation", "test", "all"), default="all",
                   help="scenarios to run (default all the suite has; report from test only)")
    p.add_argument("--out", type=_output_dir, default="benchmark_out", metavar="DIR",
                   help="output directory, created if missing and replaced whole by the results of this run "
                        "(written beside it, renamed into place at the end; default benchmark_out)")
    p.add_argument("--workers", type=_positive_int, default=2, metavar="N",
                   help="worker processes or Ray actors (default 2)")
    p.add_argument("--engine", choices=("pool", "ray"), default="pool",
                   help="pool: processes on this machine (default); ray: Ray actors (pip install \"shockenv[ray]\")")
    p.add_argument("--address", default=None, metavar="ADDR",
                   help="with --engine ray: address of a running Ray cluster (default: start a local one)")
    p.add_argument("--fidelity", choices=("full", "reduced"), default="full",
                   help="damper model: 8-state full or 4-state reduced (default full)")
    p.add_argument("--obs-mode", choices=("full", "sensors"), default=None,
                   help="the env's observation (default full: true states, the 'oracle' signal); sensors: what a "
                        "car measures, for a policy trained on it (the classic laws read info, not obs)")
    p.add_argument("--cache-dir", default=None, metavar="DIR",
                   help="where the passive front's per-road metrics are cached (default: $SHOCKENV_CACHE_DIR or "
                        "the user cache directory)")
    p.add_argument("--no-cache", action="store_true", help="neither read nor write the front cache")
    p.add_argument("--no-front", action="store_true", help="skip the passive front (vs-passive_nominal tables only)")
    _add_law_front(p)
    p.add_argument("--quiet", action="store_true", help="no progress bar, print nothing on success")
    p.set_defaults(func=_run_benchmark)


def _add_law_front(p: argparse.ArgumentParser) -> None:
    """``--law-front LAW`` (benchmark and evaluate). The law is checked when the option is given, so
    building the parser does not import the benchmark package (every ``shockenv`` command builds it)."""
    p.add_argument("--law-front", action="append", default=[], type=_law_front_name, metavar="LAW",
                   help="also measure every controller against this law's own front (the law at a grid of its "
                        "gains, on the ISO roads: the reference for a controller reading the same signals); "
                        "repeatable; a law with a default grid (an unknown name lists them)")


def _law_front_name(text: str) -> str:
    from shockenv.agents.benchmark.law_front import LAW_FRONT_GRIDS

    if text not in LAW_FRONT_GRIDS:
        raise argparse.ArgumentTypeError(f"{text!r} has no default grid of gains; laws with one: "
                                         f"{', '.join(sorted(LAW_FRONT_GRIDS))}")
    return text


def _run_benchmark(args: argparse.Namespace) -> int:
    """Handler of ``shockenv benchmark``."""
    from shockenv.agents.benchmark import (available_controllers, is_import_path, load_gains, load_suite,
                                           resolve_controllers, run_benchmark, write_results)
    from shockenv.agents.base import SignalError

    lineup = list(args.controllers) if args.controllers is not None else None
    if lineup is not None:
        known = available_controllers()
        unknown = [c for c in lineup if c not in known and not is_import_path(c)]
        if unknown:
            raise UsageError(f"unknown controller(s) {', '.join(map(repr, unknown))}; known: {', '.join(known)} "
                             f"(or an import path package.module:Attribute)")
        if len(set(lineup)) != len(lineup):
            raise UsageError("argument --controllers: a controller is given twice")
    if len(args.gains) > len(args.controller):
        raise UsageError(f"argument --gains: {len(args.gains)} gains file(s) for {len(args.controller)} --controller")
    bad = [c for c in args.controller if not is_import_path(c)]
    if bad:
        raise UsageError(f"argument --controller: {bad[0]!r} is not an import path package.module:Attribute")
    if args.address is not None and args.engine != "ray":
        raise UsageError("argument --address: only with --engine ray")
    if args.engine == "ray":
        try:
            import ray  # noqa: F401
        except ImportError:
            raise UsageError("argument --engine ray: Ray is not installed (pip install \"shockenv[ray]\")") from None
    gains = {c: load_gains(g) for c, g in zip(args.controller, args.gains)}  # ConfigError: exit 2
    if args.controller:
        from shockenv.agents.controllers import DEFAULT_CONTROLLERS

        if os.getcwd() not in sys.path:
            sys.path.insert(0, os.getcwd())  # as `python -m` would: a module in the working directory imports
        lineup = [*(lineup if lineup is not None else DEFAULT_CONTROLLERS), *args.controller]
    suite = load_suite(args.suite)  # ConfigError: exit 2
    try:
        suite = suite.select(args.split)
    except ValueError as exc:
        raise UsageError(f"argument --split: {exc}") from None
    if args.law_front and args.no_front:
        raise UsageError("argument --law-front: a law's front needs the passive front (drop --no-front)")
    try:
        controllers = resolve_controllers(lineup, gains=gains)  # bad gain files: ConfigError, exit 2
    except (ValueError, TypeError, SignalError) as exc:
        raise UsageError(f"argument --controller: {exc}") from None

    from ._output import lock

    started = time.perf_counter()
    with lock(args.out, "argument --out"):  # a second run on the same --out is refused now, not after its run
        try:
            env_kwargs = {"fidelity": args.fidelity, **({"obs_mode": args.obs_mode} if args.obs_mode else {})}
            result = run_benchmark(controllers, suite, env_kwargs=env_kwargs, workers=args.workers,
                                   progress=not args.quiet, front=not args.no_front, cache_dir=args.cache_dir,
                                   use_cache=not args.no_cache, engine=args.engine, address=args.address,
                                   law_fronts=args.law_front)
        except SignalError as exc:  # the signals contract: a controller that reads more than it declares
            raise UsageError(f"{exc}: controller rejected (declare the signal in its `signals`)") from None
        written = write_results(result, args.out)
    elapsed = time.perf_counter() - started
    n_failed = sum(len(v) for v in result.failures.values())
    for c, per in result.failures.items():
        for s, msg in per.items():
            print(f"{PROG} benchmark: {c} on {s}: {msg}", file=sys.stderr)
    if not args.quiet:
        from shockenv.agents.benchmark.report import headline_markdown

        print(headline_markdown(result))
        print(f"{len(result.controllers)} controllers x {len(result.scenarios)} scenarios "
              f"({args.fidelity} fidelity, {args.workers} {args.engine} worker{'s' if args.workers > 1 else ''}): "
              f"elapsed {elapsed:.1f} s; every split's tables in {Path(args.out) / 'summary.md'}")
        for path in written:
            print(f"wrote {path}")
    return 1 if n_failed else 0


# --------------------------------------------------------------------------- entry point
#: subcommand registrars, in ``--help`` order
def _add_forwarded(subparsers: argparse._SubParsersAction, name: str, module: str, help_text: str) -> None:
    """A subcommand whose arguments belong to ``module.main`` (which has its own parser)."""
    p = subparsers.add_parser(name, help=help_text, add_help=False, prefix_chars="\0")
    p.add_argument("args", nargs=argparse.REMAINDER)

    def handler(args: argparse.Namespace) -> int:
        import importlib
        try:
            entry = importlib.import_module(module).main
        except ImportError as exc:  # the train extra (stable-baselines3, torch) is missing
            raise UsageError(f"{name} needs the train extra (pip install \"shockenv[train]\"): {exc}") from None
        return entry(args.args)

    p.set_defaults(func=handler)


def _train_engine(argv: Sequence[str]) -> str:
    """The value of ``--engine`` in ``shockenv train``'s arguments (``sb3`` if absent)."""
    for i, arg in enumerate(argv):
        if arg == "--engine" and i + 1 < len(argv):
            return argv[i + 1]
        if arg.startswith("--engine="):
            return arg.partition("=")[2]
    return "sb3"


def _add_train(subparsers: argparse._SubParsersAction) -> None:
    """Register ``shockenv train`` (see ``agents/train.py``; ``--engine rllib``: ``agents/rllib/train.py``,
    chosen here, before SB3 is imported: the rllib extra's venv has no SB3)."""
    p = subparsers.add_parser("train", help="train a damping policy with PPO or SAC (SB3, or Ray RLlib with "
                                            "--engine rllib)", add_help=False, prefix_chars="\0")
    p.add_argument("args", nargs=argparse.REMAINDER)

    def handler(args: argparse.Namespace) -> int:
        import importlib
        rllib = _train_engine(args.args) == "rllib"
        module, extra = ("shockenv.agents.rllib.train", "rllib") if rllib else ("shockenv.agents.train", "train")
        try:
            entry = importlib.import_module(module).main
        except ImportError as exc:
            raise UsageError(f"train needs the {extra} extra (pip install \"shockenv[{extra}]\"): {exc}") from None
        return entry(args.args)

    p.set_defaults(func=handler)


def _add_evaluate(subparsers: argparse._SubParsersAction) -> None:
    """Register ``shockenv evaluate RUN_DIR`` (see ``agents/evaluate.py``)."""
    _add_forwarded(subparsers, "evaluate", "shockenv.agents.evaluate", "evaluate a trained run next to the baselines")


SUBCOMMANDS: list[Callable[[argparse._SubParsersAction], None]] = [_add_dyno, _add_benchmark, _add_train,
                                                                    _add_evaluate, _add_fit]


def build_parser() -> argparse.ArgumentParser:
    """The ``shockenv`` parser with every registered subcommand."""
    from . import __version__

    parser = _Parser(prog=PROG, description="shockenv: semi-active suspension RL environment "
                                            "with a physical monotube damper model.")
    parser.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    subparsers = parser.add_subparsers(title="commands", dest="command", metavar="COMMAND", required=True)
    for register in SUBCOMMANDS:
        register(subparsers)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Run the ``shockenv`` command line.

    Parameters
    ----------
    argv : list of str, optional
        Arguments without the program name; default ``sys.argv[1:]``.

    Returns
    -------
    int
        Exit code: 0 success, 1 run failure, 2 usage error, 130 interrupted.
    """
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except UsageError as exc:
        print(exc, file=sys.stderr)
        return 2
    except SystemExit as exc:  # --help, --version
        return exc.code if isinstance(exc.code, int) else 0
    handler: Handler = args.func
    return run_command(args.command, lambda _: handler(args))


def run_command(command: str, fn: Callable[[Sequence[str] | None], int], argv: Sequence[str] | None = None) -> int:
    """Run ``fn(argv)`` as ``shockenv <command>`` (e.g. ``scripts/train.py``): usage, config, file
    and output errors are one line on stderr and exit 2; Ctrl-C or SIGTERM exit 130."""
    from ._output import OutputError

    prog = f"{PROG} {command}"
    try:
        return fn(argv)
    except (UsageError, ConfigError, OutputError, FileNotFoundError) as exc:
        print(format_error(prog, exc), file=sys.stderr)
        return 2
    except SystemExit as exc:  # --help
        return exc.code if isinstance(exc.code, int) else 0
    except KeyboardInterrupt:
        print(f"{prog}: interrupted", file=sys.stderr)
        return 130


def format_error(prog: str, exc: BaseException) -> str:
    """``<prog>: error: <message>`` on one line (a message that already starts so is kept)."""
    msg = " ".join(str(exc).split()) or type(exc).__name__
    return msg if msg.startswith(f"{prog}: error:") else f"{prog}: error: {msg}"


if __name__ == "__main__":
    sys.exit(main())
