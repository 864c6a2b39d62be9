import pathlib
import subprocess
import sys

import ehlib

ROOT = pathlib.Path(__file__).resolve().parents[1]


def test_package_imports_from_anywhere_with_its_version_and_its_public_names(tmp_path):
    """From a folder that is not the repository, as an engineer's script would; the version is
    the one the package is installed with, and the library core loads without the rig."""
    code = ("import sys, ehlib; from ehlib.core import ident, repetitive, lifted, learning; "
            "loaded = sorted(m for m in sys.modules if m.startswith('ehlib.rig')); "
            "from ehlib.rig.simulator import Rig; "
            "print(ehlib.__version__, loaded == [], Rig.__module__)")
    out = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True,
                         text=True, check=True, timeout=120).stdout.split()
    declared = next(line.split('"')[1] for line in (ROOT / "pyproject.toml").read_text().splitlines()
                    if line.startswith("version"))
    assert out == [declared, "True", "ehlib.rig.simulator"]
    assert ehlib.__version__ == declared
