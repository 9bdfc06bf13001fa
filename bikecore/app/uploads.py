"""Uploaded parameter files: read by bikecore's readers from the app's own folder.

An upload arrives as a base64 ``data:`` URL with the browser's file name. At
most :data:`MAX_FILE_BYTES` are accepted; the file is written under a fresh
folder inside the app's temporary folder (:class:`UploadFolder`) under the
browser's name reduced to letters, digits, ``_ . -`` (:func:`local_name`: it
is never a path), read with
:func:`bikecore.parameters.read_parameter_file` (the formats of
:data:`bikecore.parameters.files.FORMATS`) or, for a TOML file of the
measured, paper-style format (top-level ``wheelbase`` and no
``[parameters]`` table), with :func:`bikecore.parameters.formats.measured.read`,
and deleted at once. Errors are bikecore's own, with the temporary path
replaced by the name the user gave.
"""

from __future__ import annotations

import base64
import binascii
import re
import shutil
import tempfile
from pathlib import Path, PurePath

from bikecore.errors import BikecoreError, FileFormatError
from bikecore.parameters import ParameterSet, read_parameter_file
from bikecore.parameters.formats import measured as measured_format
from bikecore.parameters.source import MAX_FILE_BYTES, parse_toml, read_text

#: The largest file the browser sends at all: larger than the largest upload
#: accepted (an upload is read as a file, within the readers' cap
#: :data:`~bikecore.parameters.source.MAX_FILE_BYTES`), so that a file a little
#: too large is answered with a message, not ignored.
BROWSER_MAX_BYTES = 4 * MAX_FILE_BYTES
_SUFFIX = re.compile(r"^\.[a-z0-9]{1,8}$")


class UploadFolder:
    """The app's temporary folder; each upload gets its own folder inside it."""

    def __init__(self) -> None:
        self.path = Path(tempfile.mkdtemp(prefix="bikecore-app-"))

    def remove(self) -> None:
        """Remove the folder and everything in it."""
        shutil.rmtree(self.path, ignore_errors=True)

    def read(self, contents: str, filename: str) -> ParameterSet:
        """Read one upload (a ``data:`` URL) named ``filename`` by the browser.

        Raises
        ------
        FileFormatError
            If the upload is not base64, too large, or cannot be read;
            bikecore's reader errors otherwise (ParameterError, ...).
        """
        shown = PurePath(str(filename or "upload")).name or "upload"
        data = decode(contents, shown)
        with tempfile.TemporaryDirectory(dir=self.path) as folder:
            path = Path(folder) / local_name(shown)
            path.write_bytes(data)
            try:
                return _read(path, shown)
            except BikecoreError as err:
                text = str(err)
                if str(path) not in text:
                    raise
                raise type(err)(text.replace(str(path), shown), parameter=err.parameter,
                                section=err.section) from None


def local_name(shown: str) -> str:
    """The name an upload is written under: the user's, letters, digits, ``_ . -`` only.

    Readers name a set after its file (BicycleParameters' ``<Bike>Benchmark.txt``),
    so the name is kept where it is safe; the suffix is lower-cased, as the
    readers match it, and a name that would be hidden or empty is ``upload``.
    """
    path = PurePath(shown)
    stem = re.sub(r"[^\w.-]", "_", path.stem)[:100]
    suffix = path.suffix.lower() if _SUFFIX.match(path.suffix.lower()) else (
        ".unknown" if path.suffix else "")
    if not stem or stem.startswith("."):
        stem = "upload"
    return stem + suffix


def decode(contents: str, shown: str) -> bytes:
    """The bytes of a ``data:...;base64,...`` URL, at most :data:`MAX_FILE_BYTES`."""
    head, sep, body = str(contents).partition(",")
    if not sep or not head.endswith(";base64"):
        raise FileFormatError(f"upload {shown!r} is not a file the browser sent as base64")
    if len(body) > 4 * (MAX_FILE_BYTES // 3 + 1):
        raise FileFormatError(
            f"upload {shown!r} is larger than {MAX_FILE_BYTES // 1024} KiB: parameter "
            f"files are a few KiB")
    try:
        data = base64.b64decode(body, validate=True)
    except (binascii.Error, ValueError) as err:
        raise FileFormatError(f"upload {shown!r} is not valid base64: {err}") from None
    if len(data) > MAX_FILE_BYTES:
        raise FileFormatError(
            f"upload {shown!r} has {len(data)} bytes: at most {MAX_FILE_BYTES} are "
            f"accepted")
    return data


def _is_measured(path: Path) -> bool:
    """A TOML file of the measured format: top-level ``wheelbase``, no ``[parameters]``."""
    if path.suffix != ".toml":
        return False
    try:  # read and parsed within the readers' limits
        data = parse_toml(read_text(path, "a parameter set"), path)
    except FileFormatError:
        return False  # bikecore's reader says what is wrong
    return "parameters" not in data and "wheelbase" in data


def _read(path: Path, shown: str) -> ParameterSet:
    if not _is_measured(path):
        pset = read_parameter_file(path)
        # A file without a source gets its path as its source: the server's
        # temporary path, which the page must not show.
        source = pset.source.replace(str(path), shown) if pset.source else ""
        if source in ("", shown):
            source = f"uploaded file {shown}"
        return ParameterSet(pset.values, pset.uncertainties, pset.name or PurePath(shown).stem,
                            source, pset.extras)
    measured = measured_format.read(path)
    return ParameterSet(measured.to_benchmark(), name=measured.name or PurePath(shown).stem,
                        source=measured.source or f"uploaded measured set {shown}")

