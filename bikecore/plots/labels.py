"""Placing a drawing's labels so that no two overlap.

Each :class:`Label` is a matplotlib text (or annotation) with the places it
may take, best first; :func:`place_labels` lays the figure out, then puts
each label, in turn, at its first place whose text box (as the renderer
measures it) overlaps no label placed before it, lies inside the axes and
covers none of the ``avoid`` artists (the mass centre symbols of a side
view). Where no place meets all three, the one overlapping the fewest labels,
then leaving the axes least, then covering the fewest symbols is taken.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any, cast

from matplotlib.artist import Artist
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.text import Text
from matplotlib.transforms import Bbox

#: The eight directions a label can lie from its point, as (dx, dy, ha, va),
#: best first: above and to either side, then below, then level with it.
DIRECTIONS: tuple[tuple[float, float, str, str], ...] = (
    (1, 1, "left", "bottom"), (-1, 1, "right", "bottom"),
    (1, -1, "left", "top"), (-1, -1, "right", "top"),
    (0, 1, "center", "bottom"), (0, -1, "center", "top"),
    (1, 0, "left", "center"), (-1, 0, "right", "center"),
)
#: Distances, in points, a label may lie from its point.
DISTANCES: tuple[float, ...] = (3.0, 9.0, 16.0, 26.0, 40.0, 58.0)


@dataclass(frozen=True)
class Label:
    """A text and the places it may take: keyword arguments of ``Text.set``."""

    text: Text
    places: Sequence[Mapping[str, Any]]


def around(first: tuple[float, float, str, str] | None = None) -> list[dict[str, Any]]:
    """Places of an annotation in offset points: the :data:`DIRECTIONS` by distance.

    ``first``, if given, is tried before all others, at every distance.
    """
    order = list(DIRECTIONS)
    if first is not None:
        order.remove(first)
        order.insert(0, first)
    return [{"position": (dx * d, dy * d), "ha": ha, "va": va}
            for d in DISTANCES for dx, dy, ha, va in order]


def _score(box: Bbox, placed: list[Bbox], frame: Bbox,
           avoid: list[Bbox]) -> tuple[int, float, int]:
    """(labels overlapped, area outside the axes, symbols covered) of ``box``."""
    inside = Bbox.intersection(box, frame)
    outside = box.width * box.height - (inside.width * inside.height if inside else 0.0)
    return (sum(box.overlaps(b) for b in placed), round(outside, 1),
            sum(box.overlaps(b) for b in avoid))


def place_labels(ax: Axes, labels: Sequence[Label], avoid: Sequence[Artist] = ()
                 ) -> None:
    """Move each of ``labels`` to its first place free of the others (see module).

    The figure is laid out first (``draw_without_rendering``), so the places
    are measured as the figure will be drawn.
    """
    fig = cast(Figure, ax.figure)
    get_renderer = getattr(fig.canvas, "get_renderer", None)
    if get_renderer is None:  # a canvas that cannot measure text
        return
    fig.draw_without_rendering()
    renderer = get_renderer()
    frame = ax.get_window_extent(renderer)
    boxes = [a.get_window_extent(renderer) for a in avoid]
    placed: list[Bbox] = []
    for label in labels:
        best: tuple[tuple[int, float, int], Mapping[str, Any], Bbox] | None = None
        for place in label.places:
            label.text.set(**place)
            box = label.text.get_window_extent(renderer)
            score = _score(box, placed, frame, boxes)
            if best is None or score < best[0]:
                best = (score, place, box)
            if score == (0, 0.0, 0):
                break
        if best is not None:
            label.text.set(**best[1])
            placed.append(best[2])

