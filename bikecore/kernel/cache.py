"""The folder of compiled libraries, and the record of what this user compiled in it.

bikecore compiles C into shared libraries on first use
(:mod:`bikecore.kernel.shared_library`) and keeps them in a cache folder,
``$BIKECORE_CACHE``, by default ``~/.cache/bikecore``.
Loading a shared library runs its code, so a library is loaded only if:

- the folder belongs to this user and no one else can write it (no write
  bit for the group or others). A folder that fails this, or cannot be
  created, is not used: the private folder ``~/.cache/bikecore-<uid>``
  (created with mode 0o700) is used instead, with one warning; if that
  fails too, nothing is compiled (the callers compute the same numbers
  with CasADi's virtual machine);
- its SHA-256 is the one recorded in the folder's :data:`RECORD` (in the
  format of ``sha256sum``) when this user compiled it, and both files
  belong to this user and no one else can write them.

The record of what this user built is the trust anchor: a library that is
damaged (truncated, changed) or that this user did not compile is never
loaded, and the caller compiles it anew. A new library is written under
a temporary name in the folder, recorded with the SHA-256 of the bytes
written, and renamed into place, under a lock (concurrent first uses are
safe). The bytes hashed before a library is loaded are those of the file
in the folder that only this user can write, the file then loaded.
"""

from __future__ import annotations

import contextlib
import hashlib
import os
import stat
import sys
import warnings
from collections.abc import Iterator
from pathlib import Path

#: The record of the libraries compiled in a folder: ``<sha256>  <name>`` lines.
RECORD = "SHA256SUMS"

#: Files larger than these are not read (not a library of bikecore's, not a record).
_MAX_LIBRARY = 64 * 2**20
_MAX_RECORD = 2**20

#: The folders already warned about in this process.
_warned: set[str] = set()

_OPEN_FLAGS = os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0)


def _configured() -> Path:
    root = os.environ.get("BIKECORE_CACHE")
    return Path(root) if root else Path.home() / ".cache" / "bikecore"


def fallback() -> Path:
    """The private folder used where the configured one is not: ``~/.cache/bikecore-<uid>``."""
    uid = os.getuid() if sys.platform != "win32" else 0
    return Path.home() / ".cache" / f"bikecore-{uid}"


def _private(st: os.stat_result) -> bool:
    """Whether a file or folder belongs to this user and no one else can write it."""
    if sys.platform == "win32":
        return True
    return st.st_uid == os.getuid() and not st.st_mode & 0o022


def _why_not(path: Path) -> str | None:
    """Why ``path`` cannot be the cache folder (created if absent), or None if it can."""
    try:
        path.mkdir(mode=0o700, parents=True, exist_ok=True)
        st = path.stat()
    except OSError as err:
        return f"cannot be created ({err.strerror or err})"
    if sys.platform == "win32":
        return None
    if st.st_uid != os.getuid():
        return f"belongs to another user (uid {st.st_uid})"
    if st.st_mode & 0o022:
        return f"can be written by others (mode {stat.S_IMODE(st.st_mode):#o})"
    return None


def folder() -> Path | None:
    """The cache folder, created if absent: one only this user can write, or None.

    The configured folder (``$BIKECORE_CACHE``, default ``~/.cache/bikecore``)
    if it passes, else :func:`fallback` with one warning per process.
    """
    try:
        wanted = _configured()
        resolved = Path(os.path.realpath(wanted))  # checked and used from here on
        why = _why_not(resolved)
        if why is None:
            return resolved
        spare = fallback()
    except RuntimeError:  # no home folder
        return None
    spare_why = _why_not(Path(os.path.realpath(spare))) if spare != wanted else why
    if spare_why is None:
        where = f"compiled libraries go to {spare} instead"
    else:
        where = "nothing is compiled" + (f" ({spare} {spare_why})" if spare != wanted else "")
    text = f"cache folder {wanted} {why}: {where}"
    if text not in _warned:
        _warned.add(text)
        warnings.warn(text, UserWarning, stacklevel=2)
    return Path(os.path.realpath(spare)) if spare_why is None else None


def _read_private(path: Path, limit: int) -> bytes | None:
    """The bytes of a regular file of at most ``limit`` bytes that only this user can write."""
    try:
        fd = os.open(path, _OPEN_FLAGS)
    except OSError:
        return None
    with os.fdopen(fd, "rb") as f:
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode) or not _private(st) or st.st_size > limit:
            return None
        try:
            data = f.read(limit + 1)
        except OSError:
            return None
    return data if len(data) <= limit else None


def _records(where: Path) -> dict[str, str]:
    """The SHA-256 (hex) of each library recorded in the folder ``where``, by name."""
    out = {}
    for line in (_read_private(where / RECORD, _MAX_RECORD) or b"").decode(
            "ascii", "replace").splitlines():
        digest, sep, name = line.partition("  ")
        if sep and len(digest) == 64 and name and "/" not in name:
            out[name] = digest
    return out


def trusted(path: Path) -> bool:
    """Whether ``path`` is a library this user compiled there, whole and unchanged.

    Its folder and the file belong to this user and no one else can write
    them, and its SHA-256 is the one recorded when it was compiled.
    """
    try:
        if not _private(path.parent.stat()):
            return False
    except OSError:
        return False
    digest = _records(path.parent).get(path.name)
    if digest is None:
        return False
    data = _read_private(path, _MAX_LIBRARY)
    return data is not None and hashlib.sha256(data).hexdigest() == digest


@contextlib.contextmanager
def _locked(where: Path) -> Iterator[None]:
    """Hold the folder's lock (``.lock``, an advisory lock of the whole file)."""
    if sys.platform == "win32":
        yield
        return
    import fcntl  # POSIX only

    fd = os.open(where / ".lock", os.O_RDWR | os.O_CREAT | getattr(os, "O_CLOEXEC", 0), 0o600)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX)
        yield
    finally:
        os.close(fd)


def _replace(target: Path, data: bytes) -> None:
    """Write ``data`` to ``target`` (mode 0o600) through a temporary file and a rename."""
    partial = target.with_name(f".{target.name}.{os.getpid()}.tmp")
    partial.unlink(missing_ok=True)
    try:
        fd = os.open(partial, os.O_WRONLY | os.O_CREAT | os.O_EXCL
                     | getattr(os, "O_CLOEXEC", 0), 0o600)
        with os.fdopen(fd, "wb") as f:
            f.write(data)
        os.replace(partial, target)
    except BaseException:
        with contextlib.suppress(OSError):
            partial.unlink(missing_ok=True)
        raise


def install(path: Path, library: bytes) -> None:
    """Record the SHA-256 of ``library`` and write it to ``path``, in a folder of :func:`folder`.

    Records of files no longer there are dropped. Raises OSError if the
    folder cannot be written.
    """
    where = path.parent
    digest = hashlib.sha256(library).hexdigest()
    with _locked(where):
        records = {name: d for name, d in _records(where).items()
                   if name != path.name and (where / name).exists()}
        records[path.name] = digest
        _replace(where / RECORD, "".join(f"{d}  {n}\n" for n, d in sorted(records.items()))
                 .encode())
        _replace(path, library)


__all__ = ["RECORD", "fallback", "folder", "install", "trusted"]
