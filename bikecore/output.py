"""Writing output files safely: atomically, and never over a file unasked.

Every file bikecore writes (parameter files, figures, sweep results) goes
through :func:`write_atomic`: the content is written to a temporary file in
the destination folder and moved into place in one step, so readers see the
old file (or none) or the complete new one, and an interrupted run leaves no
half-written file. Without ``force`` an existing file is never replaced,
even one that appears while the content is being written.
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import BinaryIO

from bikecore.errors import BikecoreError, OutputError, OutputExistsError


def _exists_error(path: Path) -> OutputExistsError:
    return OutputExistsError(
        f"output file {path} exists already: pass force=True (--force on the "
        f"command line) to overwrite it")


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _move_into_place(tmp: str, path: Path, force: bool) -> None:
    """Rename the written file ``tmp`` to ``path``; without ``force``, never over a file."""
    if force:
        os.replace(tmp, path)
        return
    try:
        os.link(tmp, path)  # fails, atomically, if path exists
    except FileExistsError:
        raise _exists_error(path) from None
    except OSError:  # no hard links here: check, then replace
        if path.exists():
            raise _exists_error(path) from None
        os.replace(tmp, path)


def write_atomic(path: str | os.PathLike[str], write: Callable[[BinaryIO], object],
                 force: bool = False) -> Path:
    """Write a file through a temporary file and a rename.

    Parameters
    ----------
    path : str or os.PathLike
        The file to write.
    write : callable
        Called with a binary file object open for writing; writes the content.
    force : bool, optional
        Replace ``path`` if it exists (default False).

    Returns
    -------
    pathlib.Path
        ``path``.

    Raises
    ------
    OutputExistsError
        ``path`` exists and ``force`` is false (also a FileExistsError).
    OutputError
        The file cannot be written (missing folder, permissions, ...).
    """
    path = Path(path)
    if not force and (path.exists() or path.is_symlink()):
        raise _exists_error(path)
    folder = path.parent if str(path.parent) else Path(".")
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=folder)
    except OSError as err:
        raise OutputError(
            f"output file {path} cannot be written: {err.strerror or err} "
            f"(folder {folder})") from None
    try:
        with os.fdopen(fd, "wb") as handle:
            write(handle)
            handle.flush()
            os.fsync(handle.fileno())
        os.chmod(tmp, 0o666 & ~_umask())
        _move_into_place(tmp, path, force)
    except BikecoreError:
        raise
    except OSError as err:
        raise OutputError(
            f"output file {path} cannot be written: {err.strerror or err}") from None
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)
    return path


def write_text_atomic(path: str | os.PathLike[str], text: str, force: bool = False) -> Path:
    """:func:`write_atomic` of ``text``, encoded as UTF-8."""
    data = text.encode("utf-8")
    return write_atomic(path, lambda handle: handle.write(data), force)
