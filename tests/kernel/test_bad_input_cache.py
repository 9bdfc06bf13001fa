"""What is found in the compiled cache is loaded only if this user compiled it.

Part of the bad-input catalogue (``tests/cli/test_bad_input_catalogue.py`` is the
original): the cache folder's contents are input too. A library that is
truncated, one that another program put under the expected name, a record
(``SHA256SUMS``) or a folder that others can write: none is loaded, the
command works, and where the folder itself is refused it says so in one line.

The commands run in a fresh process with ``CC`` a stand-in compiler that
copies the library compiled by this process (the real compiler takes a few
seconds, and what is tested is what is loaded, not how it is compiled);
``HOME`` is a temporary folder, for the private fallback folder.
"""

from __future__ import annotations

import hashlib
import os
import subprocess
import sys
from pathlib import Path
from typing import NamedTuple

import pytest

from bikecore import compiled
from bikecore.kernel import build
from bikecore.kernel import cache as library_cache
from bikecore.kernel.shared_library import where as library_where

pytestmark = pytest.mark.skipif(not compiled.available(), reason="no C compiler here")

_STAND_IN = """#!/bin/sh
echo compiled >> "{log}"
while [ $# -gt 0 ]; do
    if [ "$1" = "-o" ]; then cp "{library}" "$2"; fi
    shift
done
"""

_FOREIGN = r"""
#include <stdio.h>
__attribute__((constructor)) static void ran(void) {
    FILE* f = fopen("MARKER", "w");
    if (f) { fputs("the constructor ran\n", f); fclose(f); }
}
"""


class Cache(NamedTuple):
    folder: Path
    env: dict[str, str]
    log: Path
    home: Path
    library: Path  # where a command looks for the library
    whole: bytes  # the library

    def run(self, *args: str, **env: str) -> subprocess.CompletedProcess[str]:
        return subprocess.run([sys.executable, "-m", "bikecore", *args],
                              env={**self.env, **env}, capture_output=True, text=True,
                              timeout=120)

    def compiles(self) -> int:
        return len(self.log.read_text().splitlines()) if self.log.exists() else 0


@pytest.fixture
def cache(tmp_path: Path, monkeypatch) -> Cache:
    """A private cache folder holding the library a command looks for, as if compiled there."""
    lib = compiled._library()
    assert lib is not None
    cc = tmp_path / "cc"
    log = tmp_path / "compiled.log"
    cc.write_text(_STAND_IN.format(log=log, library=lib.path))
    cc.chmod(0o755)
    folder, home = tmp_path / "cache", tmp_path / "home"
    env = {**os.environ, "BIKECORE_CACHE": str(folder), "CC": str(cc), "HOME": str(home)}
    for name in ("BIKECORE_BINDING", "BIKECORE_COMPILED"):
        env.pop(name, None)
        monkeypatch.delenv(name, raising=False)
    for name in ("BIKECORE_CACHE", "CC", "HOME"):
        monkeypatch.setenv(name, env[name])
    where = library_where("whipple", compiled.sources(), compiled.BATCHES)  # as the command
    assert where is not None
    whole = lib.path.read_bytes()
    library_cache.install(where.target, whole)
    monkeypatch.undo()
    return Cache(folder, env, log, home, where.target, whole)


def _foreign(path: Path, marker: Path) -> bytes:
    """A shared library whose constructor writes ``marker``, compiled to ``path``."""
    cc = build.compiler()
    assert cc is not None
    source = path.with_name("foreign.c")
    source.write_text(_FOREIGN.replace("MARKER", str(marker)))
    subprocess.run([cc, "-shared", "-fPIC", "-o", str(path), str(source)], check=True)
    source.unlink()
    return path.read_bytes()


def _fine(done: subprocess.CompletedProcess[str]) -> bool:
    return done.returncode == 0 and "tms: critical speeds" in done.stdout


def test_a_truncated_library_is_compiled_anew(cache):
    cache.library.write_bytes(cache.whole[:len(cache.whole) // 2])  # crashed (SIGBUS)
    done = cache.run("speeds", "tms")
    assert _fine(done) and done.stderr == ""
    assert cache.compiles() == 1 and cache.library.read_bytes() == cache.whole
    assert library_cache.trusted(cache.library)


@pytest.mark.parametrize("record", ["kept", "forged by others"])
def test_a_foreign_library_is_not_loaded(cache, tmp_path, record):
    marker = tmp_path / "constructor-ran"
    foreign = _foreign(cache.library, marker)
    if record != "kept":  # a record others can write is not read
        sums = cache.folder / library_cache.RECORD
        sums.write_text(f"{hashlib.sha256(foreign).hexdigest()}  {cache.library.name}\n")
        sums.chmod(0o666)
    done = cache.run("speeds", "tms")
    assert not marker.exists()
    assert _fine(done) and done.stderr == ""
    assert cache.compiles() == 1 and cache.library.read_bytes() == cache.whole


def test_a_folder_others_can_write_is_not_used(cache, tmp_path):
    shared = tmp_path / "shared"
    shared.mkdir()
    shared.chmod(0o777)
    name = cache.library.name
    marker = tmp_path / "constructor-ran"
    foreign = _foreign(shared / name, marker)  # with a record that matches it
    (shared / library_cache.RECORD).write_text(f"{hashlib.sha256(foreign).hexdigest()}  {name}\n")
    done = cache.run("speeds", "tms", BIKECORE_CACHE=str(shared))
    fallback = cache.home / ".cache" / f"bikecore-{os.getuid()}"
    assert done.stderr == (f"bikecore speeds: warning: cache folder {shared} can be written "
                           f"by others (mode 0o777): compiled libraries go to {fallback} "
                           "instead\n")
    assert _fine(done) and not marker.exists()
    assert library_cache.trusted(fallback / name)
    assert fallback.stat().st_mode & 0o777 == 0o700
    assert sorted(p.name for p in shared.iterdir()) == sorted([name, library_cache.RECORD])


@pytest.mark.parametrize("mode", [0o777, 0o770, 0o702])
def test_one_warning_per_folder_in_a_process(tmp_path, monkeypatch, mode):
    shared = tmp_path / "shared"
    shared.mkdir()
    shared.chmod(mode)
    monkeypatch.setenv("BIKECORE_CACHE", str(shared))
    monkeypatch.setenv("HOME", str(tmp_path / "home"))
    with pytest.warns(UserWarning) as said:
        for _ in range(3):
            assert library_cache.folder() == library_cache.fallback()
    assert [str(w.message) for w in said] == [
        f"cache folder {shared} can be written by others (mode {mode:#o}): compiled "
        f"libraries go to {library_cache.fallback()} instead"]


def test_a_folder_that_cannot_be_created_is_said(tmp_path, monkeypatch):
    blocked = tmp_path / "a file"
    blocked.write_text("")
    monkeypatch.setenv("BIKECORE_CACHE", str(blocked / "cache"))
    monkeypatch.setenv("HOME", str(blocked))
    with pytest.warns(UserWarning) as said:
        assert library_cache.folder() is None
    assert [str(w.message) for w in said] == [
        f"cache folder {blocked / 'cache'} cannot be created (Not a directory): nothing is "
        f"compiled ({blocked / '.cache' / f'bikecore-{os.getuid()}'} cannot be created (Not a "
        "directory))"]


def _recorded(folder: Path) -> Path:
    folder.mkdir(mode=0o700)
    lib = folder / "whipple-0.so"
    library_cache.install(lib, b"\x7fELF not really, but recorded")
    assert library_cache.trusted(lib)
    return lib


@pytest.mark.parametrize("what", ["library", "record", "folder"])
@pytest.mark.parametrize("mode", [0o020, 0o002])
def test_nothing_others_can_write_is_trusted(tmp_path, what, mode):
    lib = _recorded(tmp_path / "cache")
    target = {"library": lib, "record": lib.parent / library_cache.RECORD,
              "folder": lib.parent}[what]
    target.chmod(target.stat().st_mode | mode)
    assert not library_cache.trusted(lib)


@pytest.mark.skipif(os.getuid() != 0, reason="only root can give a file to another user")
@pytest.mark.parametrize("what", ["library", "record", "folder"])
def test_nothing_of_another_user_is_trusted(tmp_path, what, monkeypatch):
    lib = _recorded(tmp_path / "cache")
    target = {"library": lib, "record": lib.parent / library_cache.RECORD,
              "folder": lib.parent}[what]
    os.chown(target, 12345, 12345)
    assert not library_cache.trusted(lib)
    if what == "folder":
        monkeypatch.setenv("BIKECORE_CACHE", str(lib.parent))
        monkeypatch.setenv("HOME", str(tmp_path / "home"))
        with pytest.warns(UserWarning, match=r"belongs to another user \(uid 12345\)"):
            assert library_cache.folder() == library_cache.fallback()


def test_a_changed_or_unrecorded_library_is_not_trusted(tmp_path):
    lib = _recorded(tmp_path / "cache")
    lib.write_bytes(lib.read_bytes() + b"\0")
    assert not library_cache.trusted(lib)
    other = lib.with_name("whipple-1.so")
    other.write_bytes(b"never recorded")
    other.chmod(0o600)
    assert not library_cache.trusted(other)
    # Installing another drops the records of files that are gone.
    lib.unlink()
    library_cache.install(other, b"now recorded")
    assert library_cache.trusted(other)
    text = (tmp_path / "cache" / library_cache.RECORD).read_text()
    assert text.splitlines() == [text.split()[0] + "  whipple-1.so"]
