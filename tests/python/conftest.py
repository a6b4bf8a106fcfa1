import pathlib

import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]
SHARED = REPO.parent / "shared"


@pytest.fixture(scope="session")
def shared_dir():
    if not (SHARED / "reference").is_dir():
        pytest.skip(f"reference data not found at {SHARED} (the project's ../shared folder)")
    return SHARED
