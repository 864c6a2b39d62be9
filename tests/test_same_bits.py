"""The same bits on every machine (issue 38): the numeric path calls no function whose result
depends on the CPU's SIMD path or on the C library's variant for the CPU.

Two checks:

* **a static one**, on every machine: no call of numpy's or the math module's transcendental
  functions, no ``**`` (a Python float's ``x ** 2`` is the C library's ``pow``, which rounds
  differently with and without FMA), no sort whose order of ties depends on the SIMD path, in
  ehlib (the figures' drawing code aside), the scripts and the notebooks' code cells. Each is
  ehlib's own (:mod:`ehlib._libm`, public as :mod:`ehlib.core.elementary`);
* **a dynamic one**, where the CPU has the features to switch off: the same computations
  (the cam, the rig, an identification, the designs of eq. (15) and of the learning, their
  radii and feedforwards, one reproduction of the paper's design) give the same bits with
  numpy's AVX-512 paths off, and with its AVX2 paths and the C library's FMA variants off too.
"""
import ast
import json
import os
import pathlib
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]

#: numpy's functions that round by the CPU's SIMD path or the C library's variant.
NUMPY = {"exp", "exp2", "expm1", "log", "log2", "log10", "log1p", "power", "float_power", "sin",
         "cos", "tan", "arcsin", "arccos", "arctan", "arctan2", "sinh", "cosh", "tanh", "arcsinh",
         "arccosh", "arctanh", "cbrt", "hypot", "angle", "logspace", "geomspace", "logaddexp",
         "logaddexp2", "sinc", "i0"}
MATH = {"exp", "exp2", "expm1", "log", "log2", "log10", "log1p", "pow", "sin", "cos", "tan",
        "asin", "acos", "atan", "atan2", "sinh", "cosh", "tanh", "asinh", "acosh", "atanh",
        "hypot", "cbrt", "erf", "erfc", "gamma", "lgamma", "dist"}
STABLE = {"stable", "mergesort"}


def _is_int_constant(node):
    return isinstance(node, ast.Constant) and type(node.value) is int


def findings(source, where):
    """Lines ``where:line: what`` of every forbidden call in ``source`` (Python code)."""
    out = []
    for node in ast.walk(ast.parse(source)):
        line = getattr(node, "lineno", 0)
        if isinstance(node, ast.BinOp) and isinstance(node.op, ast.Pow):
            if not (_is_int_constant(node.left) and _is_int_constant(node.right)
                    and node.right.value >= 0):
                out.append(f"{where}:{line}: '{ast.unparse(node)[:60]}': ** is the C library's "
                           f"pow for floats; np.square, x * x, elementary.ipow or .power")
        if isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name):
            module, name = node.value.id, node.attr
            if module in ("np", "numpy") and name in NUMPY:
                out.append(f"{where}:{line}: np.{name}: use ehlib.core.elementary.{name}")
            if module == "math" and name in MATH:
                out.append(f"{where}:{line}: math.{name}: use ehlib.core.elementary")
        if isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute):
            name = node.func.attr
            kind = next((k.value for k in node.keywords if k.arg == "kind"), None)
            kind = kind.value if isinstance(kind, ast.Constant) else None
            if name in ("argsort", "sort_values", "sort_index") and kind not in STABLE:
                out.append(f"{where}:{line}: {name} without kind='stable': the order of ties "
                           f"depends on the SIMD path")
            if name == "argpartition":
                out.append(f"{where}:{line}: argpartition: the order of ties depends on the "
                           f"SIMD path")
    return out


def numeric_sources():
    """``(where, source)`` of the numeric path: ehlib but its figures' drawing code and its own
    elementary functions, the scripts, and the notebooks' code cells (magics left out)."""
    out = []
    for path in sorted((ROOT / "ehlib").rglob("*.py")):
        rel = path.relative_to(ROOT).as_posix()
        if rel.startswith("ehlib/report/plots/") or rel == "ehlib/_libm.py":
            continue
        out.append((rel, path.read_text()))
    for path in sorted((ROOT / "scripts").glob("*.py")):
        out.append((path.relative_to(ROOT).as_posix(), path.read_text()))
    for path in sorted((ROOT / "notebooks").glob("*.ipynb")) + sorted((ROOT / "book").glob("*.ipynb")):
        for i, cell in enumerate(json.loads(path.read_text())["cells"]):
            if cell["cell_type"] == "code":
                code = "\n".join(l for l in "".join(cell["source"]).splitlines()
                                 if not l.lstrip().startswith(("%", "!")))
                out.append((f"{path.relative_to(ROOT).as_posix()} cell {i}", code))
    return out


def test_the_numeric_path_calls_no_function_that_rounds_by_the_cpu():
    problems = [p for where, src in numeric_sources() for p in findings(src, where)]
    assert not problems, "\n".join(problems)


@pytest.mark.parametrize("code, expected", [
    ("y = np.exp(x)", "np.exp"), ("y = math.tanh(v)", "math.tanh"), ("y = x ** 2", "**"),
    ("y = 10 ** -3", "**"), ("i = np.argsort(a)", "argsort"),
    ("t = df.sort_values('c')", "sort_values"), ("i = np.argpartition(a, 3)", "argpartition")])
def test_the_static_check_finds_each_kind_of_call(code, expected):
    found = findings(code, "example")
    assert found and expected in found[0], found


@pytest.mark.parametrize("code", ["y = np.sqrt(x)", "y = 2 ** 20", "i = np.argsort(a, kind='stable')",
                                  "y = elementary.exp(x)", "y = np.square(x)",
                                  "t = df.sort_values('c', kind='stable')"])
def test_the_static_check_lets_exact_calls_through(code):
    assert findings(code, "example") == []


# --- the dynamic check -----------------------------------------------------------------------

#: The settings compared with the machine's own: numpy's AVX-512 paths off; then its AVX2 paths
#: and the C library's AVX2/FMA variants off as well (what a CPU without them computes).
SETTINGS = {
    "numpy without AVX-512": {"NPY_DISABLE_CPU_FEATURES": "X86_V4 AVX512_ICL AVX512_SPR"},
    "numpy without AVX2, C library without FMA": {
        "NPY_DISABLE_CPU_FEATURES": "X86_V3 X86_V4 AVX512_ICL AVX512_SPR",
        "GLIBC_TUNABLES": "glibc.cpu.hwcaps=-AVX2,-FMA,-FMA4,-AVX"},
}


def _fingerprint(env):
    done = subprocess.run([sys.executable, "-m", "tests.bit_fingerprint"], cwd=ROOT,
                          env=dict(os.environ, **env), capture_output=True, text=True,
                          timeout=900)
    assert done.returncode == 0, done.stderr[-3000:]
    return json.loads(done.stdout.strip().splitlines()[-1])


@pytest.fixture(scope="module")
def own():
    return _fingerprint({})


@pytest.mark.parametrize("setting", list(SETTINGS))
def test_the_numbers_are_the_same_bits_with_the_cpus_simd_paths_off(own, setting):
    """Vacuous where the CPU lacks the features a setting switches off (said in the output)."""
    other = _fingerprint(SETTINGS[setting])
    print(f"this CPU's numpy features: {own['features']}; compared: {len(own['hashes'])} "
          f"computations under '{setting}'")
    differ = [k for k in own["hashes"] if own["hashes"][k] != other["hashes"].get(k)]
    assert not differ, f"{setting}: these computations give other bits: {differ}"
