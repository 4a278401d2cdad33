"""Installed like any package: data found through the package, nothing but ``shockenv`` importable,
and numba's cache location chosen so that a read-only install with no writable HOME still imports."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from shockenv import _jit
from shockenv.resources import config_dir, config_file, config_names, policy_dir


def test_no_top_level_agents_package(tmp_path: Path) -> None:
    """Outside the checkout (whose folder ``agents/`` is on the path only from its root), the
    install provides ``shockenv.agents`` and no ``agents``."""
    code = ("import importlib.util, shockenv.agents; "
            "print(importlib.util.find_spec('agents') is None, shockenv.agents.__name__)")
    out = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["True", "shockenv.agents"]


def test_shipped_files_are_found_by_name() -> None:
    assert {"thesis_corner", "literature_300kg"} <= set(config_names("vehicle"))
    assert {"ci", "full"} <= set(config_names("benchmark"))
    assert config_file("damper", "thesis_monotube").is_file()
    assert (policy_dir("ppo") / "model.zip").is_file()
    assert (config_dir("agents") / "hybrid.yaml").is_file()
    with pytest.raises(FileNotFoundError, match="no shipped vehicle config named 'nope'.*thesis_corner"):
        config_file("vehicle", "nope")


def test_version_has_one_source() -> None:
    from importlib.metadata import version

    import shockenv
    assert version("shockenv") == shockenv.__version__


def _unwritable(tmp_path: Path, name: str) -> Path:
    """A folder that cannot be made, even by root: its parent is a file."""
    blocker = tmp_path / "a_file"
    blocker.write_text("")
    return blocker / name


# The cache choice is tested on its own environment mapping: changing numba's variables in this
# process's os.environ would make numba reload its configuration mid-session.
def test_numba_cache_stays_in_tree_when_writable(tmp_path: Path) -> None:
    environ: dict[str, str] = {"HOME": str(tmp_path / "home")}
    assert _jit.configure_cache(tmp_path / "pkg", environ)
    assert "NUMBA_CACHE_DIR" not in environ


def test_numba_cache_falls_back_to_a_temporary_folder(tmp_path: Path) -> None:
    environ = {"HOME": str(_unwritable(tmp_path, "home"))}
    assert _jit.configure_cache(_unwritable(tmp_path, "pkg"), environ, temp_dir=str(tmp_path / "tmp"))
    assert Path(environ["NUMBA_CACHE_DIR"]).parent == tmp_path / "tmp"


def test_numba_cache_prefers_the_users_cache_folder(tmp_path: Path) -> None:
    environ = {"HOME": str(tmp_path / "home")}
    assert _jit.configure_cache(_unwritable(tmp_path, "pkg"), environ, temp_dir=str(tmp_path / "tmp"))
    assert Path(environ["NUMBA_CACHE_DIR"]) == tmp_path / "home" / ".cache" / "shockenv" / "numba"


def test_numba_cache_is_off_when_nothing_is_writable(tmp_path: Path) -> None:
    environ = {"HOME": str(_unwritable(tmp_path, "home"))}
    assert not _jit.configure_cache(_unwritable(tmp_path, "pkg"), environ,
                                    temp_dir=str(_unwritable(tmp_path, "tmp")))
    assert "NUMBA_CACHE_DIR" not in environ


def test_every_subpackage_is_listed_for_the_wheel() -> None:
    """pyproject.toml lists the packages explicitly (agents/ and configs/ are mapped into
    shockenv): a new subpackage that is not listed would be missing from the wheel."""
    tomllib = pytest.importorskip("tomllib")
    root = Path(__file__).resolve().parents[2]
    listed = set(tomllib.loads((root / "pyproject.toml").read_text())["tool"]["setuptools"]["packages"])
    found = {".".join(p.parent.relative_to(root).parts) for p in (root / "shockenv").rglob("__init__.py")}
    found |= {"shockenv." + ".".join(p.parent.relative_to(root).parts) for folder in ("agents", "configs")
              for p in (root / folder).rglob("__init__.py")}
    assert found == listed
