"""Every code block of README.md runs.

A ```python block runs in a fresh interpreter, from a temporary folder; a
```console block is ``$ bikecore ...`` lines and a ```sh block
``bikecore ...`` lines, each run in turn as ``python -m bikecore ...`` from
one temporary folder (so that a later line reads what an earlier one wrote)
and each must exit 0. Any other block, or a line of a block that is not a
``bikecore`` command, fails the test: the README shows nothing that does not
run.
"""

from __future__ import annotations

import os
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"

#: The longest a block may run, in seconds.
TIMEOUT = 600

_FENCE = re.compile(r"^```(\w*)\n(.*?)^```$", re.MULTILINE | re.DOTALL)

pytestmark = pytest.mark.skipif(not README.exists(), reason="needs a source checkout")


def _blocks() -> list[tuple[str, str]]:
    """Each fenced block of the README: its language and its text."""
    return [(m.group(1), m.group(2)) for m in _FENCE.finditer(README.read_text())]


def _commands(language: str, text: str) -> list[list[str]]:
    """The ``bikecore`` command lines of a console or sh block, as argument lists."""
    prompt = "$ bikecore " if language == "console" else "bikecore "
    lines = [line for line in text.splitlines() if line.strip()]
    if language == "sh":
        lines = [line for line in lines if not line.lstrip().startswith("#")]
    bad = [line for line in lines if not line.startswith(prompt)]
    assert not bad, f"lines of a {language} block that are not '{prompt}...': {bad}"
    return [shlex.split(line[len(prompt):], comments=True) for line in lines]


def _env() -> dict[str, str]:
    env = dict(os.environ, MPLBACKEND="Agg")
    env.pop("PYTHONPATH", None)
    return env


def _is_slow(language: str, text: str) -> bool:
    """A Python block (it solves a study) or a block of more than two commands."""
    return language == "python" or len(_commands(language, text)) > 2


def _params() -> list:
    return [pytest.param(lang, text, id=f"{i}-{lang}",
                         marks=[pytest.mark.slow] if _is_slow(lang, text) else [])
            for i, (lang, text) in enumerate(_blocks()) if lang in ("python", "console", "sh")]


def test_every_block_is_one_that_runs():
    blocks = _blocks()
    assert any(lang == "python" for lang, _ in blocks)
    assert any(lang == "console" for lang, _ in blocks)
    others = [lang or "(none)" for lang, _ in blocks if lang not in ("python", "console", "sh")]
    assert not others, f"README blocks that are not run: {others}"
    for lang, text in blocks:
        if lang != "python":
            assert _commands(lang, text)


def test_no_indented_code_block():
    outside = _FENCE.sub("", README.read_text())
    indented = [line for line in outside.splitlines() if line.startswith("    ")]
    assert not indented, f"indented code blocks, which are not run: {indented}"


def test_the_readme_is_short():
    assert len(README.read_text().splitlines()) <= 150


@pytest.mark.parametrize(("language", "text"), _params())
def test_block_runs(language, text, tmp_path):
    if language == "python":
        proc = subprocess.run([sys.executable, "-c", text], cwd=tmp_path, env=_env(),
                              capture_output=True, text=True, timeout=TIMEOUT)
        assert proc.returncode == 0, proc.stderr[-3000:]
        return
    for argv in _commands(language, text):
        proc = subprocess.run([sys.executable, "-m", "bikecore", *argv], cwd=tmp_path,
                              env=_env(), capture_output=True, text=True, timeout=TIMEOUT)
        assert proc.returncode == 0, (f"bikecore {shlex.join(argv)} exited {proc.returncode}:"
                                      f"\n{proc.stderr[-3000:]}")
        assert proc.stdout


def test_every_link_is_a_file_of_the_checkout():
    links = re.findall(r"\]\(([^)#]+)\)", README.read_text())
    assert links
    missing = [link for link in links if "://" not in link and not (ROOT / link).exists()]
    assert not missing, f"links to files that do not exist: {missing}"
