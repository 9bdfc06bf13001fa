"""Resuming a sweep: the parts folder beside its output, and the parts in it.

While a sweep runs, each finished chunk is kept (written atomically) as
``OUT.parts/chunk-NNNNNN.npz`` next to ``OUT.parts/manifest.json``, the
sweep's definition. Each part carries a stamp, the entry ``bikecore_part``:
the part format, the sweep's digest (SHA-256 of its definition), the
chunk's index and its number of points.

:func:`inspect_parts` reads the folder and changes nothing: it returns the
chunks an earlier run of the same definition finished, each one read and
checked (:func:`load_chunk`), so that a damaged part is found before
anything is computed; a folder holding another definition is refused,
saying how it differs, unless ``force`` discards it. :func:`prepare_parts`
then creates the folder (or discards and recreates it). See
``docs/sweeps.md``.
"""

from __future__ import annotations

import dataclasses
import hashlib
import io
import json
import math
import os
import re
import shutil
import tempfile
import zipfile
import zlib
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from bikecore.errors import FileFormatError, OutputError, OutputExistsError
from bikecore.output import write_atomic
from bikecore.parameters.source import MAX_FILE_BYTES, check_limits, read_bytes
from bikecore.sweep.chunk import RESULTS, chunk_keys
from bikecore.sweep.plan import SweepPlan

#: The name of the sweep definition in a parts folder.
MANIFEST = "manifest.json"
#: The entry of a part that says what it is, and its ``format``.
STAMP = "bikecore_part"
PART_FORMAT = "bikecore-sweep-part/1"
#: The largest manifest read, bytes: it holds a parameter set's name and source, each
#: read from a file of at most MAX_FILE_BYTES, which JSON escapes in up to 6 bytes a character.
MANIFEST_BYTES = 16 * MAX_FILE_BYTES
_CHUNK_RE = re.compile(r"^chunk-(\d+)\.npz$")
_ZIP_MAGIC = b"PK\x03\x04"
#: What reading a damaged archive may raise.
_READ_ERRORS = (OSError, ValueError, EOFError, RuntimeError, NotImplementedError,
                zipfile.BadZipFile, zlib.error)


def parts_dir(out: Path) -> Path:
    """The parts folder of output file ``out``: ``OUT.parts`` beside it."""
    return out.with_name(out.name + ".parts")


def _chunk_path(parts: Path, index: int) -> Path:
    return parts / f"chunk-{index:06d}.npz"


def sweep_digest(definition: Mapping[str, Any]) -> str:
    """The digest of a sweep definition that stamps its parts: 16 hex digits of SHA-256."""
    text = json.dumps(definition, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode("utf-8")).hexdigest()[:16]


# --------------------------------------------------------------------------
# The folder


def _differences(old: Mapping[str, Any], new: Mapping[str, Any]) -> list[str]:
    keys = [k for k in new if old.get(k) != new[k]]
    keys += [k for k in old if k not in new]
    shown = []
    for k in keys:
        if k == "parameters" and isinstance(old.get(k), Mapping):
            names = [n for n in new[k] if old[k].get(n) != new[k][n]]
            shown.append(f"parameters {', '.join(names)}" if names else k)
        else:
            shown.append(f"{k} ({_short(old.get(k))} before, {_short(new.get(k))} now)")
    return shown


def _short(x: Any) -> str:
    text = json.dumps(x)
    return text if len(text) <= 60 else text[:57] + "..."


def _read_manifest(parts: Path, force: bool) -> dict[str, Any] | None:
    """The definition in ``parts``; None if it is unreadable and ``force``."""
    path = parts / MANIFEST
    try:
        text = read_bytes(path, noun="sweep manifest", subject="the file",
                          cap=MANIFEST_BYTES).decode("utf-8")
        check_limits(text, path, "JSON", MANIFEST_BYTES)
        old = json.loads(text)
        if not isinstance(old, dict):
            raise ValueError("not a JSON object")
    except (OSError, ValueError, RecursionError) as err:
        if not force:
            raise FileFormatError(
                f"sweep parts folder {parts} has no readable {MANIFEST} "
                f"({err}): remove the folder, or pass force=True (--force) "
                f"to start the sweep over") from None
        return None
    return old


def _finished(parts: Path, plan: SweepPlan) -> set[int]:
    """The chunks whose part files are in ``parts``; one beyond the plan is refused."""
    found = set()
    for name in os.listdir(parts):
        m = _CHUNK_RE.match(name)
        if m is None or _chunk_path(parts, int(m.group(1))).name != name:
            continue
        index = int(m.group(1))
        if index >= plan.chunks:
            raise FileFormatError(
                f"sweep part {parts / name} is not a part of this sweep: it is chunk "
                f"{index} and the sweep has chunks 0 to {plan.chunks - 1}; delete it "
                f"and run the sweep again")
        found.add(index)
    return found


@dataclasses.dataclass(frozen=True)
class Resume:
    """What :func:`inspect_parts` found, for :func:`prepare_parts` to act on.

    ``folder``: the parts folder; ``definition``: this sweep's;
    ``finished``: the chunks found finished (and checked); ``discard``: an
    existing folder of another sweep is to be removed (``force``);
    ``create``: the folder is to be created.
    """

    folder: Path
    definition: dict[str, Any]
    finished: frozenset[int]
    discard: bool = False
    create: bool = False


def inspect_parts(parts: Path, plan: SweepPlan, definition: dict[str, Any],
                  force: bool) -> Resume:
    """Find and check the finished chunks in ``parts``, changing nothing.

    Raises OutputExistsError if ``parts`` holds another sweep and ``force``
    is false, FileFormatError if its manifest or a part is unreadable or
    damaged (whatever ``force``: a damaged part is never deleted here),
    OutputError if ``parts`` is not a folder.
    """
    if not parts.exists() and not parts.is_symlink():
        return Resume(parts, definition, frozenset(), create=True)
    if not parts.is_dir():
        raise OutputError(f"sweep parts folder {parts} is not a folder: move it away "
                          f"or give another output file")
    old = _read_manifest(parts, force)
    if old != definition:
        if not force:
            raise OutputExistsError(
                f"sweep parts folder {parts} holds the finished chunks of a "
                f"different sweep (it differs in "
                f"{'; '.join(_differences(old or {}, definition))}): it cannot be "
                f"resumed with this definition; rerun that sweep, remove the "
                f"folder, or pass force=True (--force) to start over")
        return Resume(parts, definition, frozenset(), discard=True, create=True)
    finished = _finished(parts, plan)
    digest = sweep_digest(definition)
    for index in sorted(finished):
        load_chunk(parts, plan, index, digest)
    return Resume(parts, definition, frozenset(finished))


def _create(parts: Path, definition: dict[str, Any]) -> None:
    """Create ``parts`` holding the manifest, in one step."""
    tmp = Path(tempfile.mkdtemp(prefix=f".{parts.name}.", dir=parts.parent))
    try:
        (tmp / MANIFEST).write_text(json.dumps(definition, indent=1) + "\n",
                                    encoding="utf-8")
        os.rename(tmp, parts)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise


def prepare_parts(resume: Resume) -> None:
    """Make the parts folder ready: discard and create it as ``resume`` says.

    In a folder that is kept, temporary files an interrupted run left are removed.
    """
    if resume.discard:
        shutil.rmtree(resume.folder)
    if resume.create:
        _create(resume.folder, resume.definition)
        return
    for stale in resume.folder.glob(".chunk-*.tmp"):
        stale.unlink(missing_ok=True)


# --------------------------------------------------------------------------
# One part


def save_chunk(parts: Path, index: int, arrays: Mapping[str, NDArray], digest: str) -> None:
    """Write chunk ``index`` into ``parts`` atomically, stamped with the sweep's ``digest``."""
    stamp = {"format": PART_FORMAT, "sweep": digest, "chunk": index,
             "points": len(arrays["valid"])}
    entries: dict[str, Any] = {**arrays, STAMP: np.array(json.dumps(stamp))}
    write_atomic(_chunk_path(parts, index), lambda handle: np.savez(handle, **entries),
                 force=True)


class _Damaged(Exception):
    """What is wrong with a part, as the end of a sentence about it."""


def _part_bytes(plan: SweepPlan, points: int) -> int:
    """The most bytes a part of ``points`` points of ``plan`` holds, with room to spare."""
    return (len(chunk_keys(plan)) + 1) * (8 * points + 4096) + 65536


def _check_sizes(archive: zipfile.ZipFile, cap: int) -> None:
    """Each entry is at most ``cap`` bytes (before anything is decompressed)."""
    for info in archive.infolist():
        if info.file_size > cap:
            raise _Damaged(f"is damaged: its entry {info.filename} has {info.file_size} "
                           f"bytes, more than a part of this sweep holds ({cap})")


def _check_headers(archive: zipfile.ZipFile) -> None:
    """Each entry holds the data its header says (before an array is made for it)."""
    for info in archive.infolist():
        with archive.open(info) as entry:
            version = np.lib.format.read_magic(entry)
            header = {(1, 0): np.lib.format.read_array_header_1_0,
                      (2, 0): np.lib.format.read_array_header_2_0}.get(version)
            if header is None:
                raise _Damaged(f"is not a part bikecore wrote: its entry {info.filename} "
                               f"is of .npy format {version}")
            shape, _, dtype = header(entry)
        if math.prod(shape) * dtype.itemsize > info.file_size:
            raise _Damaged(f"is damaged: its entry {info.filename} is shorter than its "
                           f"shape {shape} says")


def _read_archive(path: Path, cap: int) -> dict[str, Any]:
    """Every entry of the .npz archive ``path`` (at most ``cap`` bytes), checksums checked."""
    if not path.is_file():
        raise _Damaged("is damaged: it is not a file")
    if (size := path.stat().st_size) > cap:
        raise _Damaged(f"is not a part of this sweep: it has {size} bytes, and a part of "
                       f"this sweep at most {cap}")
    try:
        data = read_bytes(path, noun="sweep part", subject="it", cap=cap)
    except FileFormatError as err:
        raise _Damaged(str(err).removeprefix("it ")) from None
    if not data:
        raise _Damaged("is damaged: it is empty (0 bytes)")
    if (head := data[:len(_ZIP_MAGIC)]) != _ZIP_MAGIC:
        raise _Damaged(f"is damaged: it is not a NumPy .npz archive (it begins {head!r})")
    try:
        with zipfile.ZipFile(io.BytesIO(data)) as archive:
            _check_sizes(archive, cap)
            bad = archive.testzip()
            if bad is not None:
                raise _Damaged(f"is damaged: its entry {bad} fails its checksum")
            _check_headers(archive)
        with np.load(io.BytesIO(data), allow_pickle=False) as npz:
            return {key: npz[key] for key in npz.files}
    except _READ_ERRORS as err:
        raise _Damaged(f"is damaged: it is truncated or corrupt "
                       f"({' '.join(str(err).split()) or type(err).__name__})") from None


def _check_stamp(stamp: Any, index: int, digest: str) -> None:
    """The part's stamp says it is chunk ``index`` of the sweep ``digest``."""
    if stamp is None:
        raise _Damaged(f"is not a part bikecore wrote: it has no {STAMP} entry")
    meta = None
    if isinstance(stamp, np.ndarray) and stamp.dtype.kind == "U" and stamp.ndim == 0:
        try:
            meta = json.loads(str(stamp))
        except ValueError:
            pass
    if not isinstance(meta, dict) or meta.get("format") != PART_FORMAT:
        raise _Damaged(f"is not a part bikecore wrote: its {STAMP} entry is not a "
                       f"{PART_FORMAT} stamp")
    if meta.get("sweep") != digest:
        raise _Damaged(f"is not a part of this sweep: it was written for sweep "
                       f"{meta.get('sweep')!r}, this sweep is {digest!r}")
    if meta.get("chunk") != index:
        raise _Damaged(f"is not chunk {index}: its stamp says chunk {meta.get('chunk')!r}")


def _check_layout(arrays: Mapping[str, Any], plan: SweepPlan, points: int) -> None:
    """The part has this sweep's arrays, each of ``points`` values of its type."""
    expected = chunk_keys(plan)
    missing = [k for k in expected if k not in arrays]
    if missing:
        raise _Damaged(f"is damaged: it lacks {', '.join(missing)}")
    extra = sorted(set(arrays) - set(expected))
    if extra:
        raise _Damaged(f"is not a part of this sweep: it holds {', '.join(extra)}, which "
                       f"this sweep does not")
    for key in expected:
        arr, want = arrays[key], np.dtype(bool if key == "valid" else np.float64)
        if not isinstance(arr, np.ndarray) or arr.dtype != want:
            kind = arr.dtype if isinstance(arr, np.ndarray) else type(arr).__name__
            raise _Damaged(f"is damaged: {key} is {kind}, not {want}")
        if arr.shape != (points,):
            raise _Damaged(f"is damaged: {key} has shape {arr.shape}, not ({points},)")


def _first(bad: NDArray[np.bool_], values: NDArray, first: int) -> str:
    i = int(np.argmax(bad))
    more = int(bad.sum()) - 1
    return f"{float(values[i])!r} at point {first + i}" + (f" and {more} more" if more else "")


def _check_values(arrays: Mapping[str, NDArray], plan: SweepPlan, first: int) -> None:
    """NaN and infinity only where a sweep has them."""
    valid = arrays["valid"]
    for key in plan.sampled:
        bad = ~np.isfinite(arrays[key])
        if bad.any():
            raise _Damaged(f"is damaged: {key} is {_first(bad, arrays[key], first)} "
                           f"(drawn values are finite)")
    for key in RESULTS:
        arr = arrays[key]
        bad = np.isneginf(arr) if key == "stable_high" else np.isinf(arr)
        if bad.any():
            raise _Damaged(f"is damaged: {key} is {_first(bad, arr, first)} (speeds are "
                           f"finite or NaN; only stable_high may be inf)")
        bad = ~valid & ~np.isnan(arr)
        if bad.any():
            raise _Damaged(f"is damaged: {key} is {_first(bad, arr, first)} where valid is "
                           f"0 (speeds are NaN where the parameters are not physical)")


def load_chunk(parts: Path, plan: SweepPlan, index: int, digest: str) -> dict[str, NDArray]:
    """Read and check chunk ``index`` of ``plan``, of the sweep ``digest``, from ``parts``.

    Raises FileFormatError naming the part and what is wrong with it: not
    readable, empty, not an .npz archive, truncated or corrupt, not stamped
    by bikecore, of another sweep or chunk, missing or foreign arrays, the
    wrong type or shape, or NaN or infinity where a sweep has none.
    """
    path = _chunk_path(parts, index)
    first, last = plan.bounds(index)
    try:
        arrays = _read_archive(path, _part_bytes(plan, last - first))
        _check_stamp(arrays.pop(STAMP, None), index, digest)
        _check_layout(arrays, plan, last - first)
        _check_values(arrays, plan, first)
    except _Damaged as err:
        raise FileFormatError(
            f"sweep part {path} {err}; delete it and run the sweep again to compute "
            f"chunk {index} anew") from None
    return arrays

