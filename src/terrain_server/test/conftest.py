import os
import pathlib

import pytest

REPO = pathlib.Path(__file__).resolve().parents[3]


@pytest.fixture(scope="session")
def shared_dir():
    """The read-only shared data folder beside the repository (benchmarks, real terrain)."""
    path = pathlib.Path(os.environ.get("SWARM_SHARED", REPO.parent / "shared"))
    if not (path / "terrain").is_dir():
        pytest.fail(f"shared data folder not found at {path} (set SWARM_SHARED)")
    return path


@pytest.fixture(scope="session")
def repo_dir():
    return REPO
