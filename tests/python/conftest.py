"""Shared fixtures: where the test data lives (tests/data; the thesis' reference data under
tests/data/reference, provenance in its README.md). Tests read it; the product never does."""

from __future__ import annotations

import pathlib

import pytest

REPO_ROOT = pathlib.Path(__file__).resolve().parents[2]
TEST_DATA = REPO_ROOT / "tests" / "data"
REFERENCE = TEST_DATA / "reference"


@pytest.fixture(scope="session")
def reference_dir() -> pathlib.Path:
    if not REFERENCE.is_dir():
        pytest.fail(f"reference data not found at {REFERENCE}")
    return REFERENCE
