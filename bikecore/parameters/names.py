"""A name a user gives (a bicycle's, a study's, a configuration's) is one line of text.

:func:`check_name` refuses a name with a control character (Unicode's
category Cc: U+0000-U+001F, U+007F-U+009F, among them the newline and
U+0085), a line or paragraph separator (U+2028, U+2029) or a control of
bidirectional text (U+061C, U+200E, U+200F, U+202A-U+202E, U+2066-U+2069),
so that a name written into a file, a comment, a report or a page stays on
its line, cannot start another and reads as it is stored; and a name of more
than :data:`MAX_NAME` characters.
"""

from __future__ import annotations

import unicodedata
from collections.abc import Callable

from bikecore.errors import BikecoreError, ParameterError
from bikecore.parameters.checks import show

#: What a name may not hold, in words.
FORBIDDEN = ("control characters (U+0000-U+001F, U+007F-U+009F), line and "
             "paragraph separators (U+2028, U+2029) or controls of bidirectional text "
             "(U+061C, U+200E, U+200F, U+202A-U+202E, U+2066-U+2069)")

#: The longest name, in characters.
MAX_NAME = 1000

#: The controls of bidirectional text (Unicode's category Cf), which reorder
#: what a terminal or page shows.
_BIDI = frozenset([0x061C, 0x200E, 0x200F, *range(0x202A, 0x202F), *range(0x2066, 0x206A)])

_KINDS = {"Cc": "the control character", "Zl": "the line separator",
          "Zp": "the paragraph separator"}


def name_problem(text: str) -> str | None:
    r"""What is wrong with ``text`` as a name, e.g. ``holds the control character U+000A``.

    None if it is a valid name.

    Examples
    --------
    >>> name_problem("Midracer short"), name_problem("a\nb")
    (None, 'holds the control character U+000A')
    """
    if len(text) > MAX_NAME:
        return f"is {len(text)} characters long (a name has at most {MAX_NAME})"
    for ch in text:
        kind = _KINDS.get(unicodedata.category(ch))
        if kind is None and ord(ch) in _BIDI:
            kind = "the control of bidirectional text"
        if kind is not None:
            return f"holds {kind} U+{ord(ch):04X}"
    return None


def check_name(text: str, what: str,
               error: Callable[[str], BikecoreError] = ParameterError) -> str:
    """Return ``text``; raise ``error`` if it is not one line of text.

    ``what`` names it in the message, e.g. ``"parameter set name"``; the
    message gives the name (escaped) and what a name may not hold.
    """
    problem = name_problem(text)
    if problem is not None:
        raise error(f"{what} {show(text)} {problem}: a name is one line, "
                    f"without {FORBIDDEN}")
    return text


__all__: list[str] = []
