"""Write the stubs of the extension tyrefric._core with pybind11-stubgen.

    python scripts/generate_stubs.py            # rewrite python/tyrefric/_core/*.pyi
    python scripts/generate_stubs.py --check    # exit 1 if they differ (tests/python/test_repository.py)

The stubs are generated, never edited by hand: the extension's signatures are the source.
They form a stub package (``_core/__init__.pyi`` and one file per submodule) beside the
extension module; the directory holds no ``__init__.py``, so the import finds the extension.
"""

from __future__ import annotations

import argparse
import pathlib
import re
import subprocess
import sys
import tempfile
from typing import Dict

STUBS = pathlib.Path(__file__).resolve().parents[1] / "python" / "tyrefric" / "_core"


def generate() -> Dict[str, str]:
    with tempfile.TemporaryDirectory() as out:
        run = subprocess.run([sys.executable, "-m", "pybind11_stubgen", "tyrefric._core", "-o", out],
                             capture_output=True, text=True)
        if run.returncode != 0:
            raise SystemExit(f"pybind11-stubgen failed:\n{run.stdout}{run.stderr}")
        root = pathlib.Path(out) / "tyrefric" / "_core"
        return {p.name: _types_only(p.read_text()) for p in sorted(root.glob("*.pyi"))}


def _types_only(text: str) -> str:
    """Module constants keep their type, not their value: the schema's tables (output columns,
    flags) are data of the C++ side, and a new column must not change a stub."""
    return re.sub(r"^([A-Za-z_][A-Za-z0-9_]*): ([^=\n]+?) = .*$", r"\1: \2", text, flags=re.M)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--check", action="store_true", help="compare with the checked-in stubs instead of writing them")
    args = parser.parse_args()
    stubs = generate()
    current = {p.name: p.read_text() for p in sorted(STUBS.glob("*.pyi"))} if STUBS.is_dir() else {}
    if args.check:
        if current != stubs:
            changed = sorted(set(current) ^ set(stubs) | {k for k in stubs if current.get(k) != stubs[k]})
            print(f"{STUBS}: stubs out of date ({', '.join(changed)}); run python scripts/generate_stubs.py",
                  file=sys.stderr)
            return 1
        return 0
    STUBS.mkdir(exist_ok=True)
    for name in set(current) - set(stubs):
        (STUBS / name).unlink()
    for name, text in stubs.items():
        (STUBS / name).write_text(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
