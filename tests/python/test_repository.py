"""Repository checks that belong in the test command: ruff is clean, the extension's stubs
are the generated ones."""

from __future__ import annotations

import pathlib
import shutil
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


def test_ruff_is_clean():
    ruff = shutil.which("ruff")
    if ruff is None:
        pytest.fail("ruff is not installed (requirements-dev.txt)")
    run = subprocess.run([ruff, "check", "python", "tests", "benchmarks", "scripts"], cwd=ROOT,
                         capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stdout + run.stderr


def test_stubs_are_generated_from_the_extension():
    run = subprocess.run([sys.executable, str(ROOT / "scripts" / "generate_stubs.py"), "--check"],
                         capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stdout + run.stderr


def test_version_has_one_source():
    # pyproject.toml's [project] version reaches the extension through CMake (version.hpp).
    from importlib.metadata import version

    import tyrefric

    assert tyrefric.__version__ == version("tyrefric")
    text = (ROOT / "pyproject.toml").read_text()
    assert f'version = "{tyrefric.__version__}"' in text
