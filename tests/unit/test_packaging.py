"""Installed like any package: data found through the package, nothing but ``shockenv`` importable,
and numba's cache location chosen so that a read-only install with no writable HOME still imports."""

from __future__ import annotations

import json
import subprocess
import sys
import zipfile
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


@pytest.mark.parametrize("user_dir", [True, False], ids=["NUMBA_CACHE_DIR", "in-tree"])
def test_a_changed_kernel_source_deletes_the_cached_kernels(tmp_path: Path, user_dir: bool) -> None:
    """numba checks a cached kernel against its own file only; a change to any kernel source
    (here the model a kernel in another file calls) must drop the package's cached kernels,
    and nothing else: not after a change to a file without kernels, not other files' caches."""
    pkg = tmp_path / "pkg"
    (pkg / "sub").mkdir(parents=True)
    (pkg / "__init__.py").write_text("")
    model, kernel, plain = pkg / "sub" / "model.py", pkg / "kernel.py", pkg / "sub" / "plain.py"
    model.write_text("@njit\ndef f(x):\n    return x\n")
    kernel.write_text("@njit\ndef g(x):\n    return f(x)\n")
    plain.write_text("X = 1\n")
    environ = {"NUMBA_CACHE_DIR": str(tmp_path / "cache")} if user_dir else {}

    def cache_files() -> list[Path]:  # what numba would have written for the two kernel files
        files = []
        for src, name in ((kernel, "g-1"), (model, "f-1")):
            folder = _jit.kernel_cache_dir(src, environ)
            folder.mkdir(parents=True, exist_ok=True)
            for ext in ("py311.nbi", "py311.1.nbc"):
                files.append(folder / f"{src.stem}.{name}.{ext}")
                files[-1].write_text("cached")
        return files

    other = _jit.kernel_cache_dir(model, environ) / "unrelated.h-3.py311.nbi"  # no such source file
    files = cache_files()
    other.write_text("cached")
    assert _jit.invalidate_stale_kernels(pkg, environ)  # no digest yet: their sources are unknown
    assert not any(f.exists() for f in files) and other.exists()
    files = cache_files()
    assert not _jit.invalidate_stale_kernels(pkg, environ)
    plain.write_text("X = 2\n")
    assert not _jit.invalidate_stale_kernels(pkg, environ)
    assert all(f.exists() for f in files)
    model.write_text("@njit\ndef f(x):\n    return 2 * x\n")
    assert _jit.invalidate_stale_kernels(pkg, environ)
    assert not any(f.exists() for f in files) and other.exists()
    files = cache_files()
    plain.write_text("@intrinsic\ndef i(typingctx, x):\n    pass\n")  # compiled into the kernels that call it
    assert _jit.invalidate_stale_kernels(pkg, environ)
    assert not any(f.exists() for f in files) and other.exists()
    if user_dir:
        assert not (pkg / "sub" / "__pycache__").exists()  # the user's folder, not the tree


def test_kernel_cache_dir_is_where_numba_caches_the_kernels() -> None:
    """The replica of numba's locators in ``kernel_cache_dir`` finds the files numba wrote for
    shockenv's own kernels in this session's setting (a change of numba's layout fails here)."""
    import gymnasium as gym
    import numpy as np

    import shockenv
    from shockenv.envs import kernel

    env = gym.make("MonoShock-v0")
    env.reset(seed=0)
    env.step(np.zeros(env.action_space.shape, dtype=np.float32))  # loads or compiles (and caches) the kernels
    assert _jit.CACHE
    folder = _jit.kernel_cache_dir(Path(kernel.__file__))
    assert list(folder.glob("kernel.*.nbi")), f"no cached kernels of {kernel.__file__} in {folder}"
    marker = _jit.kernel_cache_dir(Path(shockenv.__file__)) / _jit.DIGEST_FILE
    assert marker.is_file()


@pytest.mark.parametrize("name", ["ppo", "ppo_preview", "sac"])
def test_shipped_models_name_no_directory_of_the_machine_they_were_trained_on(name):
    """An SB3 zip stores its attributes as JSON; its TensorBoard directory was an absolute path
    into the training run's temporary folder (agents/train.py's ForgetLogDir clears it now)."""
    with zipfile.ZipFile(policy_dir(name) / "model.zip") as z:
        data = json.loads(z.read("data"))
    assert data["tensorboard_log"] is None
    for key, value in data.items():
        assert not (isinstance(value, str) and value.startswith(("/", "~"))), key
