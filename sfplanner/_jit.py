"""``njit``: the engine's kernels, compiled by numba (cached on disk) or run as plain Python.

The small dense kernels of the engine (polytope cuts, Newton steps, the k-d forest) are written
as plain loops.  Each process decides once, at import, how they run (environment variable
``SFPLANNER_JIT``):

``compile``
    numba's nopython JIT, compiled on the first call of each kernel and cached on disk
    (``cache=True``): the first run of a fresh install spends 10-30 s compiling, later runs load
    the cache in milliseconds.  When a kernel compiles, a line on stderr says so (once, when
    stderr is a terminal).  A kernel cached by other package sources (a stamp beside numba's
    cache records :func:`cache_key`) is compiled again: numba itself checks only the kernel's own
    file, not its callees'.
``python``
    The kernels run as ordinary Python (what happens without numba): the same results
    (tests/engine/test_without_numba.py), 3-100x slower per kernel call.
``auto`` (the default)
    ``compile`` when this installation's kernels are in numba's cache (a warm-up wrote its marker
    there); otherwise ``python`` for this process, and a background process
    (``python -m sfplanner._warmup``) compiles every kernel into the cache, announced on stderr.
    A first small plan then takes about as long as a compiled one plus its interpretation
    (the README's demo: ~1.5 s instead of ~15 s of compilation), and every later process runs
    compiled.

:func:`compile_seconds` is the time this process has spent compiling; the planner's entry
points report it apart from their own time (``PlanResult.compile_seconds``).
"""
from __future__ import annotations

import functools
import hashlib
import os
import subprocess
import sys
import time
from pathlib import Path

try:  # pragma: no cover - exercised by whichever environment runs the tests
    import numba
    from numba import njit as _numba_njit

    HAVE_NUMBA = True
except ImportError:  # pragma: no cover
    HAVE_NUMBA = False

MODES = ("auto", "compile", "python")
_PKG = Path(__file__).resolve().parent
#: A background warm-up older than this is taken as dead (its lock is ignored), seconds.
STALE_LOCK = 900.0


@functools.lru_cache(maxsize=1)
def cache_key() -> str:
    """Names this installation's kernels: the numba and Python versions and every source file's
    size and modification time (an edited file gives a new key, hence a new warm-up)."""
    h = hashlib.sha1()
    h.update(f"{getattr(numba, '__version__', '') if HAVE_NUMBA else ''} {sys.version}".encode())
    for f in sorted(_PKG.rglob("*.py")):
        st = f.stat()
        h.update(f"{f.relative_to(_PKG)} {st.st_size} {st.st_mtime_ns}\n".encode())
    return h.hexdigest()[:16]


def marker_dir() -> Path:
    """Where the warm-up's marker goes: beside numba's cache (``NUMBA_CACHE_DIR``, else the
    package's ``__pycache__`` when writable, else ``~/.cache/sfplanner``)."""
    env = os.environ.get("NUMBA_CACHE_DIR")
    if env:
        return Path(env)
    pyc = _PKG / "__pycache__"
    if os.access(pyc if pyc.is_dir() else _PKG, os.W_OK):
        return pyc
    return Path.home() / ".cache" / "sfplanner"


def marker() -> Path:
    """The file a finished warm-up writes (its name holds :func:`cache_key`)."""
    return marker_dir() / f"sfplanner-kernels-{cache_key()}.ok"


def _say(text: str) -> None:
    print(f"sfplanner: {text}", file=sys.stderr, flush=True)


def _start_warmup(mark: Path) -> None:
    """Start ``python -m sfplanner._warmup`` in the background unless one is running."""
    lock = mark.with_suffix(".lock")
    try:
        if lock.exists() and time.time() - lock.stat().st_mtime < STALE_LOCK:
            _say("the kernels are still being compiled in the background; this run uses them uncompiled")
            return
        mark.parent.mkdir(parents=True, exist_ok=True)
        env = dict(os.environ, SFPLANNER_JIT="compile")
        env["PYTHONPATH"] = os.pathsep.join([str(_PKG.parent)] + [p for p in [env.get("PYTHONPATH")] if p])
        proc = subprocess.Popen([sys.executable, "-m", "sfplanner._warmup", str(mark)], env=env,
                                stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                                start_new_session=True, cwd=str(mark.parent))
        lock.write_text(str(proc.pid))  # the warm-up's process id
    except OSError as exc:  # nowhere to write, or no process: run uncompiled, compile next time
        _say(f"could not start compiling the kernels in the background ({exc}); this run uses them uncompiled")
        return
    _say("compiling kernels in the background, first run only (about a minute of one core); "
         "this run uses them uncompiled (same results, slower on large problems)")


def _decide() -> str:
    mode = os.environ.get("SFPLANNER_JIT", "auto").strip().lower() or "auto"
    if mode not in MODES:
        _say(f"SFPLANNER_JIT={mode!r} is not one of {', '.join(MODES)}; using 'auto'")
        mode = "auto"
    if not HAVE_NUMBA or os.environ.get("NUMBA_DISABLE_JIT", "0") not in ("", "0"):
        return "python"
    if mode != "auto":
        return mode
    mark = marker()
    if mark.is_file():
        return "compile"
    _start_warmup(mark)
    return "python"


MODE = _decide()

# -- compile time --------------------------------------------------------------------------
_compiled = [0.0]  # seconds spent in top-level numba compilations by this process


def compile_seconds() -> float:
    """Seconds this process has spent compiling kernels (cache loads excluded: milliseconds)."""
    return _compiled[0]


if HAVE_NUMBA and MODE == "compile":
    from numba.core import event as _event

    class _CompileTimer(_event.Listener):
        """Adds up top-level compilations (a kernel's compilation includes its callees')."""

        def __init__(self) -> None:
            self.depth = 0
            self.t0 = 0.0
            self.announced = False

        def on_start(self, event) -> None:
            if self.depth == 0:
                self.t0 = time.perf_counter()
                if not self.announced and sys.stderr is not None and sys.stderr.isatty():
                    self.announced = True
                    _say("compiling kernels, first run only (10-30 s; then cached on disk)")
            self.depth += 1

        def on_end(self, event) -> None:
            self.depth -= 1
            if self.depth == 0:
                _compiled[0] += time.perf_counter() - self.t0

    _event.register("numba:compile", _CompileTimer())


def njit(fn):
    """``fn`` compiled by numba (nopython, nogil, cached) in ``compile`` mode, else ``fn`` itself."""
    if MODE == "compile":
        disp = _numba_njit(cache=True, nogil=True)(fn)
        _drop_if_stale(disp, fn)
        return disp
    return fn


def _drop_if_stale(disp, fn) -> None:
    """Empty the kernel's numba cache when it was written by other sources than these.

    numba checks a cached kernel only against the file that defines it, but a kernel has its
    callees compiled in: after an edit of polytope.py alone, atlas.py's coordination kernel would
    load with the old cut inside (seen in development; also a ``git pull`` of an editable install).
    A stamp beside the cache names the :func:`cache_key` it was written for; another key empties
    the kernel's index (numba then compiles it again) and writes the new stamp."""
    try:
        cache = disp._cache
        stamp = Path(cache.cache_path) / f"{fn.__module__}.{fn.__qualname__}.sfplanner-key"
        key = cache_key()
        if stamp.is_file() and stamp.read_text() == key:
            return
        cache.flush()
        stamp.write_text(key)
    except (AttributeError, OSError):  # another numba, or nowhere to write: numba's own checks only
        pass


def excluding_compile_time(fn):
    """Decorate a planner entry point: the compile time spent during the call is taken out of the
    ``seconds`` of what it returns (a PlanResult or an Atlas) and reported as ``compile_seconds``."""

    @functools.wraps(fn)
    def timed(*args, **kwargs):
        c0 = compile_seconds()
        out = fn(*args, **kwargs)
        dc = compile_seconds() - c0
        if dc > 0 and hasattr(out, "compile_seconds"):
            if hasattr(out, "__dataclass_fields__"):  # a frozen PlanResult
                import dataclasses

                out = dataclasses.replace(out, seconds=max(0.0, out.seconds - dc), compile_seconds=dc)
            else:
                out.seconds = max(0.0, out.seconds - dc)
                out.compile_seconds = dc
        return out

    return timed
