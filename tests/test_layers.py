"""The package's frame: its layers hold (pyproject's import contracts) and no import hides.

An import inside a function is there only to defer a heavy dependency
(CasADi, SciPy, Dask, matplotlib, Dash, xarray) and says so in a comment on
its line or the line above; never to dodge an import that would run upward,
which the contracts (read by import-linter, which counts imports inside
functions too) would refuse anyway.
"""

from __future__ import annotations

import ast
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "bikecore"


def _function_import_groups(path: Path) -> list[tuple[int, int]]:
    """(first, last) lines of each run of import statements inside a function."""
    tree = ast.parse(path.read_text())
    groups = []
    for node in ast.walk(tree):
        if not isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            continue
        for holder in ast.walk(node):
            for field in ("body", "orelse", "finalbody"):
                stmts = getattr(holder, field, None)
                if not isinstance(stmts, list):
                    continue
                run: list[ast.stmt] = []
                for s in [*stmts, None]:
                    if isinstance(s, (ast.Import, ast.ImportFrom)):
                        run.append(s)
                    elif run:
                        groups.append((run[0].lineno, run[-1].end_lineno or run[-1].lineno))
                        run = []
    return groups


def test_every_import_inside_a_function_says_why():
    bare = []
    for path in sorted(PACKAGE.rglob("*.py")):
        lines = path.read_text().splitlines()
        for first, last in _function_import_groups(path):
            if not any("#" in line for line in lines[first - 2:last]):
                where = path.relative_to(PACKAGE.parent)
                bare.append(f"{where}:{first}: {lines[first - 1].strip()}")
    assert not bare, "imports inside functions without a comment saying what they defer:\n" + \
        "\n".join(bare)


def test_the_check_finds_a_bare_import(tmp_path):
    f = tmp_path / "m.py"
    f.write_text("def f():\n    x = 1\n    import json\n    return json, x\n")
    assert _function_import_groups(f) == [(3, 3)]


def test_no_module_imports_importlib_to_reach_bikecore():
    found = [str(p) for p in PACKAGE.rglob("*.py")
             if "import_module(" in p.read_text() and "bikecore" in p.read_text()]
    assert not found, found


@pytest.mark.skipif(shutil.which("lint-imports", path=str(Path(sys.executable).parent)) is None,
                    reason="import-linter is not installed beside this Python")
def test_the_layers_hold():
    exe = shutil.which("lint-imports", path=str(Path(sys.executable).parent))
    done = subprocess.run([exe, "--no-cache"], cwd=PACKAGE.parent, capture_output=True,
                          text=True, timeout=300)
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-2000:]
    assert "0 broken" in done.stdout
