import pathlib

import pytest

DATA = pathlib.Path(__file__).resolve().parents[1] / "data"


@pytest.fixture(scope="session")
def data_dir():
    """tests/data: the reference traces and web-game screenshots the tests read (see its README)."""
    return DATA
