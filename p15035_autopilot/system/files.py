"""Output files that appear whole or not at all (standard library only).

Every output of the package (model.yaml, metrics.json, runs.csv, figures, reports) is
written to a temporary name in the same folder, flushed and fsync'd, then renamed over
the final name (``os.replace`` is atomic on one file system). A full disk (ENOSPC), an
I/O error (EIO) or any exception while writing removes the temporary file and leaves
the final name as it was: never a truncated file under the final name.

:func:`output_error` turns such an ``OSError`` into the one line a command prints
before it exits 1.
"""

from __future__ import annotations

import contextlib
import errno
import os
from pathlib import Path
import tempfile
from typing import IO, Iterator

TEMP_PREFIX = '.tmp-'
"""Temporary files start with this (a reader that lists a folder can skip them)."""

OUTPUT_ERRNOS = (errno.ENOSPC, errno.EIO, errno.EDQUOT, errno.EROFS, errno.EFBIG,
                 errno.EACCES, errno.EPERM, errno.ENOTDIR, errno.EISDIR, errno.ENOENT,
                 errno.EEXIST, errno.ENAMETOOLONG)
"""Errors of writing an output that a command reports in one line (exit 1)."""


@contextlib.contextmanager
def atomic_open(path: str | os.PathLike, mode: str = 'w', **kwargs) -> Iterator[IO]:
    """Open a temporary file beside ``path``; rename it to ``path`` when the block ends.

    Parameters
    ----------
    path : path-like
        Final name. Its folder must exist.
    mode : str
        ``'w'`` (text, ``kwargs`` go to :func:`open`, e.g. ``newline=''``) or ``'wb'``.

    Raises
    ------
    OSError
        Writing failed (ENOSPC, EIO...): the temporary file is removed and ``path`` is
        left as it was.
    """
    if mode not in ('w', 'wb'):
        raise ValueError(f"mode must be 'w' or 'wb', not {mode!r}")
    path = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=TEMP_PREFIX + path.name + '.', dir=path.parent)
    try:
        with os.fdopen(fd, mode, **kwargs) as f:
            yield f
            f.flush()
            os.fsync(f.fileno())
        os.chmod(tmp, 0o644 & ~_umask())
        os.replace(tmp, path)
    except BaseException as exc:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        if isinstance(exc, OSError) and exc.filename is None:
            exc.filename = str(path)  # name the output, not the descriptor
        raise


def atomic_write(path: str | os.PathLike, data: str | bytes) -> Path:
    """Write ``data`` (text: UTF-8) to ``path`` through a temporary name; return ``path``."""
    with atomic_open(path, 'wb') as f:
        f.write(data.encode() if isinstance(data, str) else data)
    return Path(path)


def atomic_savefig(fig, path: str | os.PathLike, **kwargs) -> Path:
    """Save a matplotlib figure to ``path`` through a temporary name; return ``path``."""
    path = Path(path)
    kwargs.setdefault('format', path.suffix.lstrip('.') or 'png')
    with atomic_open(path, 'wb') as f:
        fig.savefig(f, **kwargs)
    return path


def output_error(exc: OSError, what: str = 'output') -> str:
    """One line for an ``OSError`` raised while writing ``what`` (no traceback)."""
    name = errno.errorcode.get(exc.errno or 0, 'error')
    where = f' ({exc.filename})' if getattr(exc, 'filename', None) else ''
    reason = exc.strerror or str(exc)
    if exc.errno == errno.ENOSPC and not reason.startswith('no space left'):
        reason = 'no space left on the device'
    tail = '' if 'nothing written' in reason else '; no partial file was left'
    return f'cannot write {what}{where}: {reason} [{name}]{tail}'


def is_output_error(exc: BaseException) -> bool:
    """Tell whether ``exc`` is a write error a command reports in one line."""
    return isinstance(exc, OSError) and exc.errno in OUTPUT_ERRNOS


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask
