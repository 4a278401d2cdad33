"""Files that ship inside the package: parameter sets, suites, gains, training configs, policies.

Everything the code reads at run time is found through :mod:`importlib.resources`, so it is
the same file in a source checkout (``configs/`` and ``agents/`` at the repository's top level,
mapped onto ``shockenv.configs`` and ``shockenv.agents`` by ``pyproject.toml``) and in an
installed wheel. A name that is not there raises :class:`FileNotFoundError` listing the names
that are.
"""

from __future__ import annotations

from importlib.resources import files
from pathlib import Path

__all__ = ["config_dir", "config_file", "config_names", "policy_dir"]


def _as_path(traversable) -> Path:
    path = Path(str(traversable))
    if not path.exists():
        raise FileNotFoundError(f"shipped data not found at {path}: is shockenv installed from a complete wheel?")
    return path


def config_dir(folder: str = "") -> Path:
    """The shipped config folder ``folder`` (``damper``, ``vehicle``, ``env``, ``benchmark``,
    ``agents``, ``train``; empty: their parent)."""
    root = _as_path(files("shockenv.configs"))
    return root / folder if folder else root


def config_names(folder: str) -> list[str]:
    """The names (file stems) of the YAML files shipped in ``folder``."""
    return sorted(p.stem for p in config_dir(folder).glob("*.yaml"))


def config_file(folder: str, name: str) -> Path:
    """The shipped YAML ``<folder>/<name>.yaml``; a missing one names what exists."""
    path = config_dir(folder) / f"{name}.yaml"
    if not path.is_file():
        raise FileNotFoundError(f"no shipped {folder} config named {name!r} (known: {', '.join(config_names(folder))})")
    return path


def policy_dir(name: str) -> Path:
    """The shipped policy ``name`` (a run directory: model, statistics, config, results)."""
    root = _as_path(files("shockenv.agents")) / "policies"
    path = root / name
    if not path.is_dir():
        known = sorted(p.name for p in root.iterdir() if p.is_dir()) if root.is_dir() else []
        raise FileNotFoundError(f"no shipped policy named {name!r} (known: {', '.join(known) or 'none'})")
    return path
