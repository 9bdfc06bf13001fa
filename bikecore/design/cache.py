"""What is built from a study, cached apart from it, keyed by the study object.

A :class:`~bikecore.design.study.Study` is a frozen description without a
cache inside. Its problem (its numbers and bounds, added to the functions
its shape shares with other studies), the quantities it uses and the
reference bicycle's values are kept here, in one
:class:`weakref.WeakKeyDictionary` per kind of thing, so that they live as
long as the study does. Values must not refer to their study.
"""

from __future__ import annotations

import functools
import weakref
from collections.abc import Callable
from typing import TypeVar

from bikecore.design.study import Study

T = TypeVar("T")


def per_study(build: Callable[[Study], T]) -> Callable[[Study], T]:
    """Call ``build(study)`` once per study object, and keep the result with it."""
    built: weakref.WeakKeyDictionary[Study, T] = weakref.WeakKeyDictionary()

    @functools.wraps(build)
    def cached(study: Study) -> T:
        try:
            return built[study]
        except KeyError:
            value = built[study] = build(study)
            return value

    return cached
