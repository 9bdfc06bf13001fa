"""The app's tests share one page: the app served to Dash's test client."""

from __future__ import annotations

from collections.abc import Iterator

import pytest
from dash_page import Page

from bikecore.app import create_app
from bikecore.app.uploads import UploadFolder


@pytest.fixture(scope="module")
def page() -> Iterator[Page]:
    folder = UploadFolder()
    try:
        yield Page(create_app(folder))
    finally:
        folder.remove()
