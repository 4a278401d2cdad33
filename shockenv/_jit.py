"""Where numba caches the compiled kernels, chosen once before numba loads.

numba writes its cache beside the source (``__pycache__``) or in the user's cache folder; in
a read-only install with no writable HOME it has neither and ``cache=True`` fails at import
("no locator available"). :func:`configure_cache` then points ``NUMBA_CACHE_DIR`` at a
per-user folder in the temporary directory, and if even that cannot be written, every kernel
compiles without a cache (:data:`CACHE` false): slower to start, identical results.

numba checks a cached kernel against its own source file only: a kernel in ``envs/kernel.py``
that calls the damper model keeps its compiled copy of the model after ``damper/model.py``
changes, and runs the old physics without a word. :func:`invalidate_stale_kernels` therefore
keeps a digest of every kernel source file beside the cache and deletes the package's cached
kernels when it changes (an edited or upgraded model recompiles once).
"""

from __future__ import annotations

import hashlib
import os
import tempfile
from collections.abc import MutableMapping
from pathlib import Path

__all__ = ["CACHE", "FASTMATH", "NJIT", "NJIT_EXACT", "NJIT_UNCACHED", "PIPELINE", "configure_cache",
           "invalidate_stale_kernels", "kernel_cache_dir"]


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


#: the file beside the package's cached kernels holding the digest of the sources they came from
DIGEST_FILE = "shockenv-kernels.sha256"


def kernel_cache_dir(py_file: Path, environ: MutableMapping[str, str] | None = None) -> Path:
    """Where numba caches the kernels of ``py_file``: under ``NUMBA_CACHE_DIR`` if set (numba's
    user-provided locator: the folder's name and the SHA-1 of its path), else beside it in
    ``__pycache__`` (numba's in-tree locator; ``configure_cache`` makes one of the two work)."""
    environ = os.environ if environ is None else environ
    folder = os.path.dirname(os.path.abspath(py_file))
    if environ.get("NUMBA_CACHE_DIR"):
        sub = "_".join([os.path.split(folder)[-1], hashlib.sha1(folder.encode()).hexdigest()])
        return Path(os.path.abspath(environ["NUMBA_CACHE_DIR"])) / sub
    return Path(folder) / "__pycache__"


def invalidate_stale_kernels(package_dir: Path | None = None,
                             environ: MutableMapping[str, str] | None = None) -> bool:
    """Delete the package's cached kernels if any kernel source file (a ``.py`` file of the
    package that uses ``njit`` or defines an ``@intrinsic``) changed since they were cached;
    True if it deleted them. The digest of the sources is kept in :data:`DIGEST_FILE` in the
    package folder's cache folder. Files that cannot be read or deleted are left (numba then
    decides, as without this)."""
    package_dir = Path(__file__).resolve().parent if package_dir is None else Path(package_dir)
    sources = []
    for path in sorted(package_dir.rglob("*.py")):
        try:
            text = path.read_bytes()
        except OSError:
            continue
        if b"njit" in text or b"@intrinsic" in text:  # compiled code, as kernels or inside them
            sources.append((path, text))
    digest = hashlib.sha256()
    for path, text in sources:
        digest.update(path.relative_to(package_dir).as_posix().encode() + b"\0" + text + b"\0")
    marker = kernel_cache_dir(package_dir / "__init__.py", environ) / DIGEST_FILE
    try:
        if marker.read_text().strip() == digest.hexdigest():
            return False
    except OSError:
        pass
    for path, _ in sources:
        folder = kernel_cache_dir(path, environ)
        for pattern in (f"{path.stem}.*.nbi", f"{path.stem}.*.nbc"):
            for cached in folder.glob(pattern):
                try:
                    cached.unlink()
                except OSError:
                    pass
    try:
        marker.parent.mkdir(parents=True, exist_ok=True)
        marker.write_text(digest.hexdigest() + "\n")
    except OSError:
        pass
    return True


#: whether the kernels are compiled with ``cache=True``
CACHE: bool = configure_cache()
if CACHE:
    invalidate_stale_kernels()

#: numba options of every shockenv kernel (``@njit(**NJIT)``, below). ``error_model="numpy"``: a division
#: by zero gives inf or NaN, which the solver's and the health guard's non-finite checks turn
#: into a status (shockenv.envs.kernel), instead of a ZeroDivisionError raised out of compiled
#: code; it also spares a branch per division (the compiled control step ~16 % faster, results
#: bit for bit the same: tests/physics/test_mount.py pins them). ``fastmath``: two of LLVM's
#: fast-math flags only, ``contract`` (a * b + c as one fused multiply-add, rounded once) and
#: ``arcp`` (x / y as x * (1 / y), one reciprocal for several divisions by the same y; within an
#: ulp of the quotient): the control step ran 1.06x faster in paired rounds (1.02x with
#: ``contract`` alone), the rig's states moved by < 3e-14 of their range. Neither lets LLVM
#: assume away NaN or inf (``nnan``/``ninf`` would drop the non-finite checks above) or reorder
#: sums (``reassoc``).
FASTMATH = {"contract", "arcp"}


def _scalar_loops_compiler():
    """numba's compiler pipeline with LLVM's loop vectorizer off while a shockenv kernel compiles.

    numba links a callee's optimised IR into every caller and optimises it again there, so the
    compiled control step holds its own copy of the LU factorisation (and of everything else),
    optimised again at each level of calls. In those later rounds the loop vectorizer turned the
    12-state factorisation's short loops into two-wide vector code (1388 lines of assembly in the
    control step's copy against 403 without it), 2.7x slower: the control step loaded from the
    cache, which runs its own copies, took 29 us against 24 us right after compiling, where the
    calls happened to reach the callees' first, once-optimised copies. Without the vectorizer
    both take 24 us (a freshly compiled step was no slower without it; ``scripts/bench_ab.py``,
    README "Kernels loaded from the cache"). The switch is numba's
    ``config.LOOP_VECTORIZE``, read while a library is optimised; it is set only for the
    duration of a shockenv compile (numba compiles under one global lock), so other numba code
    in the process keeps its own setting.

    The kernels that take compiled functions as arguments (``NJIT_UNCACHED``: the ROS2 steps,
    the rig's loops) keep numba's own pipeline: compiled inside a cached kernel (the env's
    control step) they compile under its setting, and compiled from Python (the rig) they are
    compiled in every process, whose calls reach each callee's own once-optimised code, where
    the vectorizer pays: the rig ran 1.08x faster with it (``scripts/bench_damper.py``,
    error-controlled, 135 -> 147 rig seconds per second)."""
    from numba.core import compiler, config

    class ScalarLoopsCompiler(compiler.Compiler):
        def _compile_core(self):
            saved = config.LOOP_VECTORIZE
            config.LOOP_VECTORIZE = 0
            try:
                return super()._compile_core()
            finally:
                config.LOOP_VECTORIZE = saved

    return ScalarLoopsCompiler


def _kernel_options() -> dict[str, dict]:
    """The numba options below, made on first use: they hold the compiler pipeline, whose module
    imports numba, and ``import shockenv`` alone should not (numba reads its threading layer
    from the environment that ``shockenv/__init__.py`` sets first)."""
    pipeline = _scalar_loops_compiler()
    return {
        "PIPELINE": pipeline,
        "NJIT": {"cache": CACHE, "error_model": "numpy", "fastmath": FASTMATH, "pipeline_class": pipeline},
        # the same for kernels that take compiled functions as arguments (numba cannot cache those);
        # numba's own pipeline (see _scalar_loops_compiler)
        "NJIT_UNCACHED": {"cache": False, "error_model": "numpy", "fastmath": FASTMATH},
        # without the fast-math flags, for a kernel whose results are defined bit for bit by NumPy
        # arithmetic (the reward terms: tests/unit/test_reward_kernel.py). fastmath=False is spelled
        # out: numba gives a callee that leaves it unset its caller's flags, and keeps that compiled
        # copy for Python's calls too
        "NJIT_EXACT": {"cache": CACHE, "error_model": "numpy", "fastmath": False, "pipeline_class": pipeline},
    }


_OPTIONS: dict[str, dict] = {}


def __getattr__(name: str):
    """``NJIT``, ``NJIT_UNCACHED``, ``NJIT_EXACT`` (options of every shockenv kernel:
    ``@njit(**NJIT)``) and ``PIPELINE`` (their compiler pipeline), made on first access."""
    if name in ("PIPELINE", "NJIT", "NJIT_UNCACHED", "NJIT_EXACT"):
        if not _OPTIONS:
            _OPTIONS.update(_kernel_options())
        return _OPTIONS[name]
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
