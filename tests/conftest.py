"""Shared test fixtures: reference tables (see tests/data/reference/README.md)."""

from pathlib import Path

import numpy as np
import pytest

REFERENCE_DIR = Path(__file__).parent / "data" / "reference"


def load_reference(name: str) -> dict[str, np.ndarray]:
    """Load a reference csv as a dict of column name -> float array."""
    path = REFERENCE_DIR / name
    with path.open() as fh:
        header = fh.readline().strip().split(",")
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    return {col: data[:, i] for i, col in enumerate(header)}


@pytest.fixture(scope="session")
def reference():
    """Callable fixture: reference("file.csv") -> dict of columns."""
    return load_reference
