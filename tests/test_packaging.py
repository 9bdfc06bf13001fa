"""The wheel carries the generated model code."""

from __future__ import annotations

import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.slow
@pytest.mark.skipif(not (ROOT / "pyproject.toml").exists(), reason="needs a source checkout")
def test_wheel_contains_generated_code(tmp_path):
    subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--quiet",
                    "--wheel-dir", str(tmp_path), str(ROOT)],
                   check=True, capture_output=True, text=True)
    (wheel,) = tmp_path.glob("bikecore-*.whl")
    names = set(zipfile.ZipFile(wheel).namelist())
    for name in ("whipple.py", "whipple.c", "whipple.h", "__init__.py"):
        assert f"bikecore/generated/{name}" in names
    assert "bikecore/data/meijaard2007.toml" in names
    assert "bikecore/data/studies/midracer.toml" in names
    assert not any(n.startswith(("generated/", "derive/", "tests/")) for n in names)
