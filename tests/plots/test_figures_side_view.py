"""The side view's labels never overlap, on the shipped and on random bicycles.

Each figure is laid out as it is drawn and every pair of its texts (the
labels of the mass centres, wheelbase, trail and head angle, the note on the
gyration circles and the title) is checked by the renderer's extents of
their text boxes. Random bicycles come from ``tests/helpers/strategies.py``.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from strategies import random_bicycle

from bikecore import plots
from bikecore.parameters import SHIPPED, load
from bikecore.plots.labels import Label, around, place_labels


def _boxes(fig):
    fig.draw_without_rendering()
    renderer = fig.canvas.get_renderer()
    (ax,) = fig.axes
    return {t.get_text(): t.get_window_extent(renderer)
            for t in [*ax.texts, ax.title] if t.get_text()}


def _overlapping(fig):
    boxes = _boxes(fig)
    return [(a, b) for (a, box_a), (b, box_b) in itertools.combinations(boxes.items(), 2)
            if box_a.overlaps(box_b)]


def _check(p, name):
    fig = plots.side_view_figure(p, name=name)
    boxes = _boxes(fig)
    labels = {text.split(" ")[0] for text in boxes}
    assert {"wheelbase", "trail", "head", "total", "thin", name.split(" ")[0]} <= labels
    assert _overlapping(fig) == [], name


@pytest.mark.parametrize("name", list(SHIPPED))
def test_shipped_side_views_have_no_overlapping_labels(name):
    _check(load(name), name)


def test_random_side_views_have_no_overlapping_labels():
    rng = np.random.default_rng(20071)
    for k in range(20):
        _check(random_bicycle(rng), f"random {k}")


@pytest.mark.slow
def test_two_hundred_random_side_views_have_no_overlapping_labels():
    rng = np.random.default_rng(2007)
    for k in range(200):
        _check(random_bicycle(rng), f"random {k}")


def test_the_check_finds_overlapping_labels():
    # Without placing them, labels at one point overlap; placed, they do not.
    fig, ax = plots.new_axes(None, (4.0, 3.0))
    ax.set(xlim=(0, 1), ylim=(0, 1))
    texts = [ax.annotate(f"label {k}", (0.5, 0.5), xytext=(0, 0),
                         textcoords="offset points") for k in range(4)]
    assert len(_overlapping(fig)) == 6
    place_labels(ax, [Label(t, around()) for t in texts])
    assert _overlapping(fig) == []


def test_labels_stay_inside_the_axes_where_there_is_room(benchmark):
    fig = plots.side_view_figure(benchmark, name="benchmark")
    boxes = _boxes(fig)
    frame = fig.axes[0].get_window_extent(fig.canvas.get_renderer())
    for text, box in boxes.items():
        if text != "benchmark":
            assert frame.x0 <= box.x0 and box.x1 <= frame.x1, text
            assert frame.y0 <= box.y0 and box.y1 <= frame.y1, text
