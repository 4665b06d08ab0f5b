"""``import tyrefric`` is light (issue 16: <= 0.1 s): the public names resolve on first use,
the same objects as their modules', and the names type checkers see are the same table."""

from __future__ import annotations

import ast
import pathlib
import subprocess
import sys

import pytest

import tyrefric

HEAVY = ("numpy", "pandas", "matplotlib", "scipy", "cantools", "can", "tyrefric._core")


def test_import_loads_no_heavy_module():
    code = f"import sys, tyrefric; print(' '.join(m for m in {HEAVY!r} if m in sys.modules))"
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60, check=True)
    assert run.stdout.strip() == ""


@pytest.mark.parametrize("name", tyrefric.__all__)
def test_public_name_is_its_modules_object(name):
    import importlib

    module = importlib.import_module(tyrefric._PUBLIC[name])
    expected = module if module.__name__ == f"tyrefric.{name}" else getattr(module, name)
    assert getattr(tyrefric, name) is expected
    assert name in dir(tyrefric)


def test_first_use_imports_what_the_name_needs():
    code = ("import sys, tyrefric; assert 'numpy' not in sys.modules; e = tyrefric.Estimator(); "
            "out = e.step({k: 0.0 for k in __import__('tyrefric.estimator').estimator.INPUT_COLUMNS}); "
            "print('numpy' in sys.modules, type(out).__name__)")
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60, check=True)
    assert run.stdout.split() == ["True", "dict"]


def test_unknown_name_is_an_attribute_error():
    with pytest.raises(AttributeError, match="module 'tyrefric' has no attribute 'no_such_name'"):
        tyrefric.no_such_name  # noqa: B018
    with pytest.raises(ImportError, match="no_such_name"):
        exec("from tyrefric import no_such_name", {})


def test_type_checking_block_names_the_same_table():
    tree = ast.parse(pathlib.Path(tyrefric.__file__).read_text())
    block = next(node for node in tree.body if isinstance(node, ast.If) and getattr(node.test, "id", "") == "TYPE_CHECKING")
    seen = {}
    for node in block.body:
        assert isinstance(node, ast.ImportFrom)
        for alias in node.names:
            assert alias.asname == alias.name  # an explicit re-export
            seen[alias.name] = node.module if node.module != "tyrefric" else f"tyrefric.{alias.name}"
    assert seen == tyrefric._PUBLIC


def test_other_submodules_resolve_on_first_use_too():
    code = "import tyrefric; print(tyrefric._core.__name__, tyrefric.sim.__name__)"
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60, check=True)
    assert run.stdout.split() == ["tyrefric._core", "tyrefric.sim"]
