"""Tests of the ``shockenv`` command line (``shockenv dyno``) and the rig plots.

Runs are a quarter cycle at 5-10 Hz (a few hundred fast-solver steps); the numba kernels
compile once per process and are shared by all tests.
"""

from __future__ import annotations

import csv
from pathlib import Path

import pytest

from shockenv.cli import main

REPO = Path(__file__).resolve().parents[2]
ROD_AREA_M2 = 1.0387e-4  # pi/4 * (11.5 mm)^2
P_ATM_PA = 101325.0
QUICK = ["--cycles", "0.25"]


def _read_csv(path: Path) -> tuple[list[str], list[list[float]]]:
    with path.open(newline="") as fh:
        rows = list(csv.reader(fh))
    return rows[0], [[float(x) for x in row] for row in rows[1:]]


def _first(path: Path, header_name: str) -> float:
    header, rows = _read_csv(path)
    return rows[0][header.index(header_name)]


def _is_png(path: Path) -> bool:
    return path.is_file() and path.stat().st_size > 1000 and path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_default_run_writes_csv_and_png(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                        capsys: pytest.CaptureFixture[str]) -> None:
    monkeypatch.chdir(tmp_path)
    assert main(["dyno", *QUICK]) == 0
    out = capsys.readouterr().out
    assert _is_png(tmp_path / "dyno.png")
    header, rows = _read_csv(tmp_path / "dyno.csv")
    assert all(name.endswith("]") and " [" in name for name in header)  # every column has its unit
    assert header[0] == "time [s]"
    assert {"x [m]", "v [m/s]", "p_r [Pa]", "force_rig [N]"} <= set(header)
    assert len(rows) == 251  # 0.05 s at the default 2e-4 s step
    assert rows[0][header.index("force_rig [N]")] == pytest.approx(-197.0, abs=1.0)
    # the summary names the case, the static force and both files
    assert "100 mm/s, 5 Hz" in out and "-197.2" in out
    assert "wrote dyno.csv" in out and "wrote dyno.png" in out


def test_quiet_prints_nothing(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                              capsys: pytest.CaptureFixture[str]) -> None:
    monkeypatch.chdir(tmp_path)
    assert main(["dyno", *QUICK, "--quiet"]) == 0
    assert capsys.readouterr().out == ""
    assert (tmp_path / "dyno.csv").is_file()


def test_frequency_sweep_writes_one_csv_per_case_and_one_plot(tmp_path: Path,
                                                              monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    assert main(["dyno", *QUICK, "--freq", "5", "10", "--csv", "sweep.csv", "--plot", "sweep.png"]) == 0
    assert sorted(p.name for p in tmp_path.glob("*.csv")) == ["sweep_100mmps_10Hz.csv", "sweep_100mmps_5Hz.csv"]
    assert sorted(p.name for p in tmp_path.glob("*.png")) == ["sweep.png"]
    assert _is_png(tmp_path / "sweep.png")
    # 0.25 cycle at 10 Hz is half as long as at 5 Hz
    assert len(_read_csv(tmp_path / "sweep_100mmps_10Hz.csv")[1]) == 126


def test_amplitude_cases(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    assert main(["dyno", *QUICK, "--xmax", "0.002", "--freq", "8", "--start", "extension"]) == 0
    header, rows = _read_csv(tmp_path / "dyno.csv")
    x = [row[header.index("x [m]")] for row in rows]
    assert max(x) == pytest.approx(0.002, rel=5e-3)  # a quarter cycle from rest reaches the amplitude
    assert min(x) >= 0.0


def test_set_gas_pressure_changes_static_force(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    assert main(["dyno", *QUICK, "--set", "gas.pressure_pa=5e5"]) == 0
    expected = -(5e5 - P_ATM_PA) * ROD_AREA_M2  # about -42 N
    assert _first(tmp_path / "dyno.csv", "force_rig [N]") == pytest.approx(expected, rel=0.01)


def test_config_file(tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]) -> None:
    config = REPO / "configs" / "damper" / "variants" / "entrained_air_5pct.yaml"
    monkeypatch.chdir(tmp_path)
    assert main(["dyno", *QUICK, "--config", str(config)]) == 0
    assert "thesis_monotube_air_5pct" in capsys.readouterr().out
    assert _first(tmp_path / "dyno.csv", "force_rig [N]") == pytest.approx(-197.0, abs=1.0)


@pytest.mark.parametrize(("argv", "names"), [
    (["--set", "tube.rod_diameter_m=-1"], ["--set", "rod_diameter_m", "-1"]),
    (["--set", "nope.x=1"], ["--set", "nope"]),
    (["--set", "gas.pressure_pa=high"], ["--set", "gas.pressure_pa", "high"]),
    (["--freq", "-1"], ["--freq", "-1"]),
    (["--freq", "abc"], ["--freq", "abc"]),
    (["--cycles", "0"], ["--cycles", "0"]),
    (["--vmax", "0.1", "--xmax", "0.01"], ["--xmax", "--vmax"]),
    (["--config", "no/such/file.yaml"], ["--config", "file.yaml"]),
    (["--csv", "no/such/dir/out.csv"], ["--csv", "no/such/dir"]),
])
def test_usage_errors_exit_2_with_one_line(argv: list[str], names: list[str], tmp_path: Path,
                                           monkeypatch: pytest.MonkeyPatch,
                                           capsys: pytest.CaptureFixture[str]) -> None:
    monkeypatch.chdir(tmp_path)
    assert main(["dyno", *QUICK, *argv]) == 2
    captured = capsys.readouterr()
    err = captured.err.strip()
    assert "\n" not in err and "Traceback" not in err
    assert err.startswith("shockenv dyno: error:")
    for name in names:
        assert name in err
    assert not list(tmp_path.iterdir())  # nothing run, nothing written


def test_no_subcommand_is_a_usage_error(capsys: pytest.CaptureFixture[str]) -> None:
    assert main([]) == 2
    assert "COMMAND" in capsys.readouterr().err


def test_help_exits_0(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["dyno", "--help"]) == 0
    assert "--vmax" in capsys.readouterr().out


def test_plot_functions_write_png(tmp_path: Path) -> None:
    from shockenv.damper import Damper
    from shockenv.plotting import plot_rig, plot_sweep
    from shockenv.rig import SineStroke, run_rig

    damper = Damper()
    runs = [run_rig(damper, SineStroke(f, peak_velocity_mps=0.1, cycles=0.25)) for f in (5.0, 10.0)]
    assert plot_rig(runs[0], tmp_path / "one.png", title="custom title") == tmp_path / "one.png"
    assert plot_sweep(runs, tmp_path / "many.png") == tmp_path / "many.png"
    assert _is_png(tmp_path / "one.png") and _is_png(tmp_path / "many.png")
    with pytest.raises(ValueError):
        plot_sweep([], tmp_path / "none.png")


def test_plots_leave_pyplot_alone(tmp_path: Path) -> None:
    import sys

    from shockenv.damper import Damper
    from shockenv.plotting import plot_rig
    from shockenv.rig import SineStroke, run_rig

    run = run_rig(Damper(), SineStroke(10.0, peak_velocity_mps=0.1, cycles=0.25))
    pyplot = sys.modules.get("matplotlib.pyplot")
    figures_before = list(pyplot.get_fignums()) if pyplot is not None else None
    plot_rig(run, tmp_path / "a.png")
    if pyplot is None:
        assert "matplotlib.pyplot" not in sys.modules
    else:
        assert pyplot.get_fignums() == figures_before


def test_train_and_evaluate_forward_to_their_own_parsers(capsys):
    pytest.importorskip("stable_baselines3")
    assert main(["train", "--algo", "ppo", "--print-config"]) == 0
    assert "MonoShock-v0" in capsys.readouterr().out
    assert main(["train", "--algo", "ppo", "--set", "gamme=0.9", "--print-config"]) == 2
    assert "gamme" in capsys.readouterr().err


# --------------------------------------------------------------------------- CLI error classes
def _one_line_error(capsys: pytest.CaptureFixture[str], command: str, *names: str) -> str:
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and "Traceback" not in err, err
    assert err.startswith(f"shockenv {command}: error:"), err
    for name in names:
        assert name in err, (name, err)
    return err


@pytest.mark.parametrize(("argv", "names"), [
    (["benchmark", "--out", "afile/sub"], ["--out", "afile"]),             # parent is a file: unwritable
    (["benchmark", "--out", "afile"], ["--out", "not a directory"]),
    (["benchmark", "--out", "users"], ["--out", "users", "not written by shockenv"]),
    (["benchmark", "--suite", "no_such_suite"], ["no_such_suite"]),
    (["benchmark", "--suite", "ci", "--split", "nope"], ["--split", "nope"]),
    (["benchmark", "--workers", "0"], ["--workers", "0"]),
    (["dyno", "--csv", "afile/out.csv"], ["--csv", "afile"]),
    (["dyno", "--plot", "users"], ["--plot", "users", "is a directory"]),
    (["evaluate", "no_such_run"], ["run_dir", "no_such_run"]),
    (["evaluate", "ppo", "--workers", "0"], ["--workers", "0"]),
    (["evaluate", "ppo", "--controllers", "nope"], ["--controllers", "nope"]),
    (["evaluate", "ppo", "--suite", "no_such_suite"], ["no_such_suite"]),
    (["evaluate", "ppo", "--out", "afile"], ["--out", "afile"]),
    (["train", "--algo", "ppo", "--name", "a/b"], ["--name", "a/b"]),
    (["train", "--algo", "nope"], ["--algo", "nope"]),
    (["train", "--algo", "ppo", "--config", "missing.yaml"], ["missing.yaml"]),
    (["train", "--algo", "ppo", "--out", "afile"], ["--out", "afile"]),
])
def test_usage_and_file_errors_of_every_command(argv: list[str], names: list[str], tmp_path: Path,
                                                monkeypatch: pytest.MonkeyPatch,
                                                capsys: pytest.CaptureFixture[str]) -> None:
    """One line on stderr, exit 2, before any work: nothing new appears in the directory."""
    if argv[0] in ("train", "evaluate"):
        pytest.importorskip("stable_baselines3")
    monkeypatch.chdir(tmp_path)
    (tmp_path / "afile").write_text("x")
    (tmp_path / "users").mkdir()
    (tmp_path / "users" / "mine.txt").write_text("keep")
    before = sorted(p.name for p in tmp_path.rglob("*"))
    assert main(argv) == 2
    _one_line_error(capsys, argv[0], *names)
    assert sorted(p.name for p in tmp_path.rglob("*")) == before
    assert (tmp_path / "users" / "mine.txt").read_text() == "keep"


@pytest.fixture()
def broken_runs(tmp_path: Path) -> Path:
    """Copies of the shipped policy with a corrupt model.zip, a truncated vecnormalize.pkl, a
    vecnormalize.pkl holding something else, and no config.yaml."""
    import shutil

    shipped = REPO / "agents" / "policies" / "ppo"
    for name in ("bad_model", "bad_stats", "foreign_stats", "no_config"):
        d = tmp_path / name
        d.mkdir()
        for f in ("config.yaml", "model.zip", "vecnormalize.pkl"):
            shutil.copy(shipped / f, d / f)
    (tmp_path / "bad_model" / "model.zip").write_bytes(b"not a zip")
    data = (shipped / "vecnormalize.pkl").read_bytes()
    (tmp_path / "bad_stats" / "vecnormalize.pkl").write_bytes(data[: len(data) // 3])
    import pickle
    (tmp_path / "foreign_stats" / "vecnormalize.pkl").write_bytes(pickle.dumps({"a": 1}))
    (tmp_path / "no_config" / "config.yaml").unlink()
    return tmp_path


@pytest.mark.parametrize(("run", "names"), [
    ("bad_model", ["model.zip", "PPO model"]),
    ("bad_stats", ["vecnormalize.pkl", "not readable"]),
    ("foreign_stats", ["vecnormalize.pkl", "dict"]),
    ("no_config", ["config.yaml"]),
])
def test_corrupt_run_files_are_named(run: str, names: list[str], broken_runs: Path,
                                     monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]) -> None:
    pytest.importorskip("stable_baselines3")
    monkeypatch.chdir(broken_runs)
    assert main(["evaluate", run, "--suite", "ci", "--no-progress"]) == 2
    _one_line_error(capsys, "evaluate", run, *names)
    assert not list((broken_runs / run).glob("evaluation_*"))


def test_forwarded_help_exits_0(capsys: pytest.CaptureFixture[str]) -> None:
    pytest.importorskip("stable_baselines3")
    assert main(["evaluate", "--help"]) == 0
    assert "--controllers" in capsys.readouterr().out


def test_dyno_refuses_an_output_in_use(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                       capsys: pytest.CaptureFixture[str]) -> None:
    """A second run on the same files is refused at once (the lock names the holder)."""
    import os
    import socket

    monkeypatch.chdir(tmp_path)
    (tmp_path / ".dyno.csv.lock").write_text(f"{socket.gethostname()} {os.getppid()}\n")  # a live process
    assert main(["dyno", *QUICK]) == 2
    _one_line_error(capsys, "dyno", "dyno.csv", "in use by another run")
    assert not (tmp_path / "dyno.csv").exists() and not (tmp_path / "dyno.png").exists()
    # a lock left by a dead process is taken over
    (tmp_path / ".dyno.csv.lock").write_text(f"{socket.gethostname()} 999999999\n")
    assert main(["dyno", *QUICK, "--quiet"]) == 0
    assert (tmp_path / "dyno.csv").is_file() and not (tmp_path / ".dyno.csv.lock").exists()


def test_interrupted_dyno_write_keeps_the_previous_files(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                                         capsys: pytest.CaptureFixture[str]) -> None:
    """Ctrl-C while the CSV is written: exit 130, the earlier CSV and plot intact, no temp files."""
    import shockenv.plotting as plotting

    monkeypatch.chdir(tmp_path)
    assert main(["dyno", *QUICK, "--quiet"]) == 0
    before = {p.name: p.read_bytes() for p in tmp_path.iterdir()}

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(plotting, "plot_rig", interrupted)  # after the CSV was written to its temp file
    assert main(["dyno", *QUICK, "--quiet", "--set", "gas.pressure_pa=5e5"]) == 130
    assert "interrupted" in capsys.readouterr().err
    assert {p.name: p.read_bytes() for p in tmp_path.iterdir()} == before
