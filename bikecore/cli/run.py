"""One run of a command: what its output has said so far.

:func:`bikecore.cli.main` makes one :class:`Run` and passes it, with the
parsed arguments, to the command. It is the one place warnings are caught
(:meth:`Run.show_warning` stands for :func:`warnings.showwarning` while the
command runs) and the one place they are printed, each once, as
``bikecore COMMAND: warning: ...``. It also knows whether the CSV header has
been printed, and in which format the command prints.
"""

from __future__ import annotations

import argparse
import contextlib
import sys
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field

from bikecore.errors import BikecoreError


def output_format(args: argparse.Namespace) -> str:
    """``text``, ``json`` or ``csv``: ``--format``, or ``json`` for ``--json``."""
    chosen = getattr(args, "format", None)
    if getattr(args, "json", False):
        if chosen not in (None, "json"):
            raise BikecoreError(f"--json and --format {chosen} disagree: give one "
                                f"(--json is --format json)")
        return "json"
    return chosen or "text"


@dataclass
class Run:
    """The output state of one command.

    Attributes
    ----------
    command : str
        The command's name, in every warning line.
    format : str
        ``text``, ``json`` or ``csv`` (:func:`output_format`).
    strict : bool
        ``--strict``: every broken physical-sense rule is an error.
    said : set of str
        The warnings printed so far, and the notes of the bicycles loaded.
    csv_header : bool
        Whether the CSV header line has been printed.
    """

    command: str
    format: str = "text"
    strict: bool = False
    said: set[str] = field(default_factory=set)
    csv_header: bool = False
    _held: list[str] | None = None

    @classmethod
    def of(cls, args: argparse.Namespace) -> Run:
        """The run of the parsed arguments ``args``: their command, format and ``--strict``."""
        return cls(args.command, output_format(args), bool(getattr(args, "strict", False)))

    def _print(self, text: str) -> None:
        self.said.add(text)
        print(f"bikecore {self.command}: warning: {text}", file=sys.stderr)

    def warn(self, text: str) -> None:
        """Print ``text`` as a warning, unless it has been said.

        A text that ends with ``": NOTE"`` for a ``NOTE`` already said (a
        bicycle's note, met again under its name by an analysis) has been said.
        """
        if text in self.said or any(text.endswith(f": {n}") for n in self.said):
            return
        self._print(text)

    def loaded(self, bike: str, notes: Sequence[str]) -> None:
        """Print each note of the bicycle ``bike``, just loaded, as ``BIKE: NOTE``.

        Every bicycle given says its notes; an analysis that meets them again
        does not.
        """
        for note in notes:
            self._print(f"{bike}: {note}")
            self.said.add(note)

    def show_warning(self, message: Warning | str, *_: object, **__: object) -> None:
        """What :func:`warnings.showwarning` is while the command runs."""
        if self._held is not None:
            self._held.append(str(message))
        else:
            self.warn(str(message))

    @contextlib.contextmanager
    def holding(self) -> Iterator[list[str]]:
        """Keep the warnings raised inside in the list given, instead of printing them."""
        outer, self._held = self._held, []
        try:
            yield self._held
        finally:
            self._held = outer

