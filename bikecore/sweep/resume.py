"""Resuming a sweep: the parts folder beside its output.

While a sweep runs, each finished chunk is kept (written atomically) as
``OUT.parts/chunk-NNNNNN.npz`` next to ``OUT.parts/manifest.json``, the
sweep's definition. :func:`open_parts` returns the chunks an earlier run of
the same definition finished, so that only the others are computed; a
folder holding another definition is refused, saying how it differs,
unless ``force`` discards it. See ``bikecore/docs/sweeps.md``.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import tempfile
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from bikecore.errors import FileFormatError, OutputExistsError
from bikecore.sweep.chunk import chunk_keys
from bikecore.sweep.plan import SweepPlan

#: The name of the sweep definition in a parts folder.
MANIFEST = "manifest.json"
_CHUNK_RE = re.compile(r"^chunk-(\d+)\.npz$")


def parts_dir(out: Path) -> Path:
    """The parts folder of output file ``out``: ``OUT.parts`` beside it."""
    return out.with_name(out.name + ".parts")


def _chunk_path(parts: Path, index: int) -> Path:
    return parts / f"chunk-{index:06d}.npz"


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
    try:
        old = json.loads((parts / MANIFEST).read_text(encoding="utf-8"))
        if not isinstance(old, dict):
            raise ValueError("not a JSON object")
    except (OSError, ValueError) as err:
        if not force:
            raise FileFormatError(
                f"sweep parts folder {parts} has no readable {MANIFEST} "
                f"({err}): remove the folder, or pass force=True (--force) "
                f"to start the sweep over") from None
        return None
    return old


def _finished(parts: Path) -> set[int]:
    """The chunks in ``parts``, after removing stale temporary files."""
    for stale in parts.glob(".*.tmp"):
        stale.unlink(missing_ok=True)
    return {int(m.group(1)) for f in os.listdir(parts) if (m := _CHUNK_RE.match(f))}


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


def open_parts(parts: Path, definition: dict[str, Any], force: bool) -> set[int]:
    """Return the finished chunks in ``parts``, creating it for a new sweep."""
    if parts.exists():
        old = _read_manifest(parts, force)
        if old == definition:
            return _finished(parts)
        if not force:
            raise OutputExistsError(
                f"sweep parts folder {parts} holds the finished chunks of a "
                f"different sweep (it differs in "
                f"{'; '.join(_differences(old or {}, definition))}): it cannot be "
                f"resumed with this definition; rerun that sweep, remove the "
                f"folder, or pass force=True (--force) to start over")
        shutil.rmtree(parts)
    _create(parts, definition)
    return set()


def save_chunk(parts: Path, index: int, arrays: Mapping[str, NDArray]) -> None:
    """Write chunk ``index`` into ``parts`` atomically."""
    from bikecore.output import write_atomic

    write_atomic(_chunk_path(parts, index),
                 lambda handle: np.savez(handle, **arrays),  # type: ignore[arg-type]
                 force=True)


def load_chunk(parts: Path, plan: SweepPlan, index: int) -> dict[str, NDArray]:
    """Read chunk ``index`` of ``plan`` from ``parts``; FileFormatError if damaged."""
    path = _chunk_path(parts, index)
    first, last = plan.bounds(index)
    try:
        with np.load(path, allow_pickle=False) as npz:
            arrays = {k: npz[k] for k in chunk_keys(plan)}
        for key, arr in arrays.items():
            if arr.shape != (last - first,):
                raise ValueError(f"{key} has shape {arr.shape}, not ({last - first},)")
    except (OSError, ValueError, KeyError, EOFError) as err:
        raise FileFormatError(
            f"sweep part {path} is damaged ({err}): delete it and rerun the "
            f"sweep to compute that chunk again") from None
    return arrays


__all__ = ["MANIFEST", "parts_dir", "open_parts", "save_chunk", "load_chunk"]
