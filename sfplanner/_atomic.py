"""Output files written atomically: the target is either as it was or complete, never partial.

:func:`atomic_output` opens a temporary file beside the target (``<name>.sfplanner-<pid>-<hex>.tmp``,
mode ``0o666 & ~umask`` as ``open`` gives), and renames it over the target when the block ends;
on any exception, KeyboardInterrupt (Ctrl-C, SIGINT) included, the temporary file is removed and
the target is left as it was.  One left by a killed process (SIGKILL) is removed by the next
write to the same path once its process is gone.  Used by atlas saves, the HTML export and the
CLI's ``--json``/``--plot``.
"""
from __future__ import annotations

import contextlib
import errno
import os
import re
import secrets
from pathlib import Path
from typing import IO, Any, Iterator

_TMP = re.compile(r"\.sfplanner-(\d+)-[0-9a-f]{8}\.tmp$")


def tmp_name(path: Path) -> Path:
    """A fresh temporary name beside ``path`` naming this process."""
    return path.with_name(f"{path.name}.sfplanner-{os.getpid()}-{secrets.token_hex(4)}.tmp")


def remove_stale_tmp(path: Path) -> None:
    """Remove temporary files of earlier writes to ``path`` whose process is gone (a SIGKILL)."""
    try:
        names = os.listdir(path.parent)
    except OSError:
        return
    for name in names:
        if not name.startswith(path.name + ".sfplanner-"):
            continue
        m = _TMP.search(name[len(path.name):])
        if m is None or int(m.group(1)) == os.getpid():
            continue
        try:
            os.kill(int(m.group(1)), 0)
            continue  # that process is alive: maybe writing right now
        except ProcessLookupError:
            pass
        except (PermissionError, OverflowError, OSError):
            continue
        try:
            os.unlink(path.parent / name)
        except OSError:
            pass


@contextlib.contextmanager
def atomic_output(path: str | os.PathLike, mode: str = "wb", *, encoding: str | None = None,
                  special: str = "write") -> Iterator[IO[Any]]:
    """A file object for writing ``path`` atomically (see the module docstring).

    A symbolic link is followed (its target is replaced or created).  A target that
    exists and is not a regular file (a device such as ``/dev/stdout``, a FIFO): with
    ``special="write"`` it is written directly (nothing to replace, nothing left behind), with
    ``"refuse"`` an OSError (EEXIST), as a rename would replace the device itself.
    """
    p = Path(path)
    if p.exists() and not p.is_file():  # (exists() follows links: a dangling one is written through)
        if special == "refuse":
            raise OSError(errno.EEXIST, "it exists and is not a regular file; not replaced", str(p))
        with open(p, mode, encoding=encoding) as fh:
            yield fh
        return
    if p.is_symlink():
        p = Path(os.path.realpath(p))
    remove_stale_tmp(p)
    tmp = tmp_name(p)
    created = False
    try:
        fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)  # 0o666 & ~umask, as open() does
        created = True
        with os.fdopen(fd, mode, encoding=encoding) as fh:
            yield fh
        os.replace(tmp, p)
    except BaseException:  # KeyboardInterrupt too: no temporary file is left behind
        if created:
            try:
                os.unlink(tmp)
            except OSError:
                pass
        raise
