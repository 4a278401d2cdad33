"""Where numba caches the compiled kernels, chosen once before numba loads.

numba writes its cache beside the source (``__pycache__``) or in the user's cache folder; in
a read-only install with no writable HOME it has neither and ``cache=True`` fails at import
("no locator available"). :func:`configure_cache` then points ``NUMBA_CACHE_DIR`` at a
per-user folder in the temporary directory, and if even that cannot be written, every kernel
compiles without a cache (:data:`CACHE` false): slower to start, identical results.
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import MutableMapping
from pathlib import Path

__all__ = ["CACHE", "NJIT", "NJIT_UNCACHED", "configure_cache"]


def _writable(folder: Path) -> bool:
    """Can files be created in ``folder`` (made if missing)? Tried for real: ``os.access``
    answers yes to root on read-only mounts."""
    try:
        folder.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryFile(dir=folder):
            return True
    except OSError:
        return False


def configure_cache(package_dir: Path | None = None, environ: MutableMapping[str, str] | None = None,
                    temp_dir: str | None = None) -> bool:
    """Set ``NUMBA_CACHE_DIR`` in ``environ`` (default ``os.environ``) where numba's own
    locations are not writable; True if kernels can be cached. A ``NUMBA_CACHE_DIR`` the user
    set is respected. ``temp_dir`` defaults to :func:`tempfile.gettempdir`."""
    environ = os.environ if environ is None else environ
    package_dir = Path(__file__).resolve().parent if package_dir is None else package_dir
    if environ.get("NUMBA_CACHE_DIR"):
        return _writable(Path(environ["NUMBA_CACHE_DIR"]))
    if _writable(package_dir / "__pycache__"):
        return True  # numba's in-tree locator works
    candidates = []
    if environ.get("XDG_CACHE_HOME"):
        candidates.append(Path(environ["XDG_CACHE_HOME"]) / "shockenv" / "numba")
    home = Path(environ["HOME"]) if environ.get("HOME") else Path(os.path.expanduser("~"))
    if home.is_absolute() and home != Path("/"):
        candidates.append(home / ".cache" / "shockenv" / "numba")
    uid = os.getuid() if hasattr(os, "getuid") else os.getpid()
    candidates.append(Path(temp_dir or tempfile.gettempdir()) / f"shockenv-numba-{uid}")
    for folder in candidates:
        if _writable(folder):
            environ["NUMBA_CACHE_DIR"] = str(folder)
            return True
    return False


#: whether the kernels are compiled with ``cache=True``
CACHE: bool = configure_cache()

#: numba options of every shockenv kernel (``@njit(**NJIT)``). ``error_model="numpy"``: a division
#: by zero gives inf or NaN, which the solver's and the health guard's non-finite checks turn
#: into a status (shockenv.envs.kernel), instead of a ZeroDivisionError raised out of compiled
#: code; it also spares a branch per division (the compiled control step ~16 % faster, results
#: bit for bit the same: tests/physics/test_mount.py pins them)
NJIT = {"cache": CACHE, "error_model": "numpy"}
#: the same for kernels that take compiled functions as arguments (numba cannot cache those)
NJIT_UNCACHED = {"cache": False, "error_model": "numpy"}
