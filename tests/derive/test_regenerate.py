"""``generated/`` is exactly what ``make derive`` writes."""

from __future__ import annotations

import difflib
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
PINS = {"sympy": "1.14.0", "casadi": "3.8.2"}


def _versions_pinned() -> bool:
    from importlib.metadata import version

    return all(version(name) == pin for name, pin in PINS.items())


@pytest.mark.slow
@pytest.mark.skipif(not (ROOT / "derive").is_dir(), reason="needs a source checkout")
def test_generated_folder_is_up_to_date(tmp_path):
    if not _versions_pinned():
        pytest.skip(f"regeneration is checked with {PINS}")
    env = dict(os.environ, PYTHONHASHSEED="0")
    for extra in ([], ["--analyses"]):  # as `make derive` runs it
        subprocess.run([sys.executable, str(ROOT / "derive" / "generate.py"), *extra,
                        str(tmp_path)], check=True, cwd=ROOT, env=env, capture_output=True,
                       text=True)
    fresh = {p.name for p in tmp_path.iterdir()}
    committed = {p.name for p in (ROOT / "generated").iterdir()
                 if p.is_file() and not p.name.endswith(".pyc")}
    problems = []
    for name in sorted(fresh | committed):
        old_path, new_path = ROOT / "generated" / name, tmp_path / name
        old = old_path.read_text().splitlines(keepends=True) if old_path.exists() else []
        new = new_path.read_text().splitlines(keepends=True) if new_path.exists() else []
        if old != new:
            problems.extend(difflib.unified_diff(
                old, new, f"generated/{name}", f"regenerated/{name}"))
    assert not problems, ("generated/ is out of date; run `make derive`:\n"
                          + "".join(problems))
