"""Safe output: every file or directory a command writes appears whole or not at all.

* :func:`replace_dir` yields a fresh temporary directory next to the target; on success the
  target is replaced by it whole (stale files of an earlier run go with the old directory).
* :func:`replace_files` yields temporary paths next to each target file and renames them all
  into place at the end; :func:`write_text` is the one-file case.
* Both hold a lock (an ``O_EXCL`` lock file ``.<name>.lock`` beside the target, naming the
  process) from the start of the run, so a second run on the same output is refused at once
  (:class:`OutputBusy`) instead of mixing files. A lock left by a dead process is taken over.
  The lock is re-entrant within a process (a command may take it before running and the writer
  again when writing).
* While the temporary output is being written, SIGTERM raises ``KeyboardInterrupt`` like
  Ctrl-C does, so the temporary files are removed and the previous output stays as it was; the
  final renames run with SIGINT and SIGTERM blocked (delivered right after).

An existing target directory is replaced only if it is empty or was written by shockenv
(it holds :data:`MARKER`, or ``results.json`` of an earlier benchmark or evaluation):
``--out .`` never deletes a user's files (:class:`OutputError`).
"""

from __future__ import annotations

import contextlib
import os
import shutil
import signal
import socket
import tempfile
import threading
from collections.abc import Iterator, Sequence
from pathlib import Path

__all__ = ["MARKER", "OutputBusy", "OutputError", "check_dir_target", "check_file_target", "check_parent_dir", "lock",
           "replace_dir", "replace_files", "write_text"]

#: file written into every output directory, marking it as replaceable by a later run
MARKER = ".shockenv-output"
_LEGACY_MARKERS = ("results.json",)
_HELD: dict[Path, int] = {}  # lock paths this process holds -> depth


class OutputError(ValueError):
    """An output path that cannot be written (or must not be replaced); the message names it."""


class OutputBusy(OutputError):
    """Another run is writing the same output."""


def _lock_path(target: Path) -> Path:
    return target.parent / f".{target.name}.lock"


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def _writable_dir(path: Path, what: str, target: Path) -> None:
    """``path`` (an existing ancestor of ``target``) must be a writable directory."""
    if not path.is_dir():
        raise OutputError(f"{what}: {str(path)!r} is not a directory (in {str(target)!r})")
    if not os.access(path, os.W_OK | os.X_OK):
        raise OutputError(f"{what}: directory {str(path)!r} is not writable (in {str(target)!r})")


def _existing_ancestor(path: Path) -> Path:
    p = path.absolute().parent
    while not p.exists() and p != p.parent:
        p = p.parent
    return p


def _check_not_busy(target: Path, what: str) -> None:
    lock_file = _lock_path(target)
    if lock_file.resolve() in _HELD or not lock_file.exists():
        return
    owner = _owner(lock_file)
    if owner is not None and _is_live(owner):
        raise OutputBusy(f"{what}: {str(target)!r} is in use by another run ({owner[1]} on {owner[0]}; "
                         f"lock {str(lock_file)!r})")


def check_dir_target(target: str | Path, what: str = "--out") -> Path:
    """Check, before any work, that ``target`` can become an output directory; return it.

    Raises :class:`OutputError` naming ``what`` and the path: an existing non-directory, a
    directory not written by shockenv (and not empty), a parent that cannot be created or is
    not writable, or :class:`OutputBusy` if another run holds it.
    """
    target = Path(target)
    if target.name in ("", ".", "..") or str(target) in ("", "/"):
        raise OutputError(f"{what}: {str(target)!r} is not a directory name")
    if target.exists():
        if not target.is_dir():
            raise OutputError(f"{what}: {str(target)!r} exists and is not a directory")
        if not _replaceable(target):
            raise OutputError(f"{what}: {str(target)!r} exists and was not written by shockenv (no {MARKER}); "
                              f"refusing to replace it: give a new or empty directory")
    _writable_dir(_existing_ancestor(target), what, target)
    _check_not_busy(target, what)
    return target


def check_parent_dir(target: str | Path, what: str) -> Path:
    """Check, before any work, that the directory ``target`` exists or can be created, and that
    new entries can be written in it (a parent of run directories, e.g. ``train --out``)."""
    target = Path(target)
    if target.exists() and not target.is_dir():
        raise OutputError(f"{what}: {str(target)!r} exists and is not a directory")
    _writable_dir(target if target.is_dir() else _existing_ancestor(target), what, target)
    return target


def check_file_target(target: str | Path, what: str) -> Path:
    """Check, before any work, that the file ``target`` can be written; return it."""
    target = Path(target)
    if target.name in ("", ".", ".."):
        raise OutputError(f"{what}: expected a file name, got {str(target)!r}")
    if target.is_dir():
        raise OutputError(f"{what}: {str(target)!r} is a directory")
    if not target.parent.is_dir():
        raise OutputError(f"{what}: directory {str(target.parent)!r} does not exist (in {str(target)!r})")
    _writable_dir(target.parent, what, target)
    _check_not_busy(target, what)
    return target


def _replaceable(path: Path) -> bool:
    names = {p.name for p in path.iterdir()}
    return not names or MARKER in names or any(m in names for m in _LEGACY_MARKERS)


# --------------------------------------------------------------------------- lock
def _owner(lock_file: Path) -> tuple[str, int] | None:
    try:
        host, _, pid = lock_file.read_text(encoding="utf-8").strip().partition(" ")
        return host, int(pid)
    except (OSError, ValueError):
        return None


def _is_live(owner: tuple[str, int]) -> bool:
    host, pid = owner
    return host != socket.gethostname() or _alive(pid)  # another host's process: assume alive


@contextlib.contextmanager
def lock(target: str | Path, what: str = "output") -> Iterator[Path]:
    """Hold the lock of ``target`` (re-entrant in this process); :class:`OutputBusy` if another
    live process holds it."""
    target = Path(target)
    lock_file = _lock_path(target.absolute())
    key = lock_file.resolve()
    if key in _HELD:
        _HELD[key] += 1
        try:
            yield lock_file
        finally:
            _HELD[key] -= 1
        return
    for attempt in (0, 1):
        try:
            fd = os.open(lock_file, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
        except FileExistsError:
            owner = _owner(lock_file)
            if attempt == 0 and owner is not None and not _is_live(owner):
                with contextlib.suppress(FileNotFoundError):
                    lock_file.unlink()  # left by a process that died
                continue
            who = f"{owner[1]} on {owner[0]}" if owner else "unknown process"
            raise OutputBusy(f"{what}: {str(target)!r} is in use by another run ({who}; lock {str(lock_file)!r})") \
                from None
        except OSError as exc:
            raise OutputError(f"{what}: cannot write in {str(lock_file.parent)!r}: {exc.strerror}") from None
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            fh.write(f"{socket.gethostname()} {os.getpid()}\n")
        break
    _HELD[key] = 1
    try:
        yield lock_file
    finally:
        del _HELD[key]
        with contextlib.suppress(FileNotFoundError):
            lock_file.unlink()


# --------------------------------------------------------------------------- signals
def _raise_interrupt(signum: int, frame: object) -> None:
    raise KeyboardInterrupt(f"signal {signal.Signals(signum).name}")


@contextlib.contextmanager
def _sigterm_interrupts() -> Iterator[None]:
    """SIGTERM raises KeyboardInterrupt while the temporary output is written (main thread only)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGTERM, _raise_interrupt)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


@contextlib.contextmanager
def _signals_blocked() -> Iterator[None]:
    """SIGINT and SIGTERM wait until the block ends (the renames are not interrupted halfway)."""
    mask = {signal.SIGINT, signal.SIGTERM}
    if not hasattr(signal, "pthread_sigmask"):
        yield
        return
    old = signal.pthread_sigmask(signal.SIG_BLOCK, mask)
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old)


# --------------------------------------------------------------------------- writers
@contextlib.contextmanager
def replace_dir(target: str | Path, what: str = "--out") -> Iterator[Path]:
    """Yield a temporary directory next to ``target``; on success it replaces ``target`` whole.

    On any exception (Ctrl-C and SIGTERM included) the temporary directory is removed and
    ``target`` is left as it was.
    """
    target = check_dir_target(target, what)
    target.absolute().parent.mkdir(parents=True, exist_ok=True)
    with lock(target, what):
        tmp = Path(tempfile.mkdtemp(prefix=f".{target.name}.tmp-", dir=target.absolute().parent))
        try:
            with _sigterm_interrupts():
                yield tmp
                (tmp / MARKER).write_text("written by shockenv; the next run on this directory replaces it whole\n",
                                          encoding="utf-8")
            with _signals_blocked():
                old = None
                if target.exists():
                    old = Path(tempfile.mkdtemp(prefix=f".{target.name}.old-", dir=target.absolute().parent))
                    os.replace(target, old / target.name)
                os.replace(tmp, target)
            if old is not None:
                shutil.rmtree(old, ignore_errors=True)
        except BaseException:
            shutil.rmtree(tmp, ignore_errors=True)
            raise


@contextlib.contextmanager
def replace_files(targets: Sequence[str | Path], what: str = "output") -> Iterator[list[Path]]:
    """Yield a temporary path next to each target (same suffix); on success each is renamed onto
    its target. On any exception the temporary files are removed and the targets left as they were."""
    paths = [Path(t) for t in targets]
    if len({p.absolute() for p in paths}) != len(paths):
        raise OutputError(f"{what}: the same file is given twice in {[str(p) for p in paths]}")
    for p in paths:
        check_file_target(p, what)
    with contextlib.ExitStack() as stack:
        for p in sorted(paths, key=lambda q: str(q.absolute())):
            stack.enter_context(lock(p, what))
        temps = [p.parent / f".{p.stem}.tmp-{os.getpid()}-{i}{p.suffix}" for i, p in enumerate(paths)]
        try:
            with _sigterm_interrupts():
                yield temps
            missing = [str(p) for p, t in zip(paths, temps) if not t.is_file()]
            if missing:
                raise OutputError(f"{what}: nothing was written for {missing}")
            with _signals_blocked():
                for p, t in zip(paths, temps):
                    os.replace(t, p)
        finally:
            for t in temps:
                with contextlib.suppress(FileNotFoundError):
                    t.unlink()


def write_text(path: str | Path, text: str, what: str = "output") -> Path:
    """Write ``text`` (UTF-8) to ``path`` through a temporary file and a rename; return the path."""
    path = Path(path)
    with replace_files([path], what) as (tmp,):
        tmp.write_text(text, encoding="utf-8")
    return path
