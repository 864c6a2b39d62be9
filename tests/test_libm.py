"""ehlib's own elementary functions (:mod:`ehlib._libm`, public as :mod:`ehlib.core.elementary`):
within an ulp or so of the C library's, the same bits compiled and as plain Python, the rounding
perturbation one ulp on a fixed pattern, and wrong arguments named."""
import json
import math
import os
import subprocess
import sys

import numpy as np
import pytest

from ehlib import _libm
from ehlib.core import elementary

RNG = np.random.default_rng(38)


def ulps(a, b):
    a, b = np.asarray(a, float), np.asarray(b, float)
    spacing = np.spacing(np.maximum(np.abs(a), np.abs(b)))
    return np.where(a == b, 0.0, np.abs(a - b) / spacing)


CASES = {
    "sin": (elementary.sin, math.sin, np.r_[RNG.uniform(-10, 10, 20000),
                                            RNG.uniform(-1e7, 1e7, 5000)], 1.0),
    "cos": (elementary.cos, math.cos, np.r_[RNG.uniform(-10, 10, 20000),
                                            RNG.uniform(-1e7, 1e7, 5000)], 1.0),
    "exp": (elementary.exp, math.exp, np.r_[RNG.uniform(-700, 700, 10000),
                                            RNG.uniform(-1, 1, 10000)], 1.0),
    "log": (elementary.log, math.log, np.r_[RNG.uniform(1e-300, 10, 10000),
                                            1 + RNG.uniform(-1e-6, 1e-6, 2000)], 1.0),
    "expm1": (elementary.expm1, math.expm1, np.r_[RNG.uniform(-5, 5, 10000),
                                                  RNG.uniform(-1e-5, 1e-5, 5000)], 1.0),
    "tanh": (elementary.tanh, math.tanh, np.r_[RNG.uniform(-25, 25, 10000),
                                               RNG.uniform(-1e-3, 1e-3, 5000)], 3.0),
}


@pytest.mark.parametrize("name", list(CASES))
def test_each_function_is_within_its_ulps_of_the_c_library(name):
    ours, theirs, x, limit = CASES[name]
    error = ulps(ours(x), [theirs(v) for v in x])
    print(f"{name}: largest {error.max():.0f} ulp, {np.mean(error == 0):.1%} the same bits")
    assert error.max() <= limit


def test_the_two_argument_and_complex_functions_agree_with_numpy():
    y, x = RNG.standard_normal((2, 5000)) * 10.0 ** RNG.uniform(-3, 3, (2, 5000))
    assert ulps(elementary.arctan2(y, x), np.arctan2(y, x)).max() <= 1
    z = x + 1j * y
    assert ulps(elementary.cabs(z), np.abs(z)).max() <= 2
    assert ulps(elementary.angle(z), np.angle(z)).max() <= 1
    assert np.allclose(elementary.cexp(1j * x[:50]), np.exp(1j * x[:50]), rtol=1e-15, atol=0)
    assert np.allclose(elementary.cpower(z[:50], 0.7), z[:50] ** 0.7, rtol=1e-14, atol=0)
    assert elementary.cabs(3e200 + 4e200j) == pytest.approx(5e200, rel=1e-15)


def test_special_values_are_those_of_the_c_library():
    assert elementary.exp(0.0) == 1.0 and elementary.exp(-math.inf) == 0.0
    assert elementary.exp(1000.0) == math.inf and elementary.log(0.0) == -math.inf
    assert math.isnan(elementary.log(-1.0)) and math.isnan(elementary.sin(math.inf))
    assert math.copysign(1, elementary.sin(-0.0)) < 0 and elementary.cos(0.0) == 1.0
    assert elementary.tanh(30.0) == 1.0 and elementary.tanh(-30.0) == -1.0
    for y, x in [(0.0, 1.0), (0.0, -1.0), (-0.0, -1.0), (1.0, 0.0), (-1.0, 0.0), (0.0, -0.0),
                 (math.inf, math.inf), (1.0, -math.inf)]:
        assert elementary.arctan2(y, x) == math.atan2(y, x), (y, x)


def test_scalars_give_floats_and_arrays_keep_their_shape():
    assert type(elementary.sin(1.0)) is float and type(elementary.exp(np.float64(1.0))) is float
    assert elementary.log(np.ones((2, 3))).shape == (2, 3)
    assert elementary.ipow(np.array([2.0, 3.0]), 4).tolist() == [16.0, 81.0]
    assert elementary.ipow(1.5, 0) == 1.0 and elementary.ceil_log2(8.0) == 3
    assert elementary.ceil_log2(8.000001) == 4 and elementary.ceil_log2(0.3) == -1
    g = elementary.geomspace(0.1, 999.0, 7)
    assert g[0] == 0.1 and g[-1] == 999.0 and np.all(np.diff(g) > 0)


@pytest.mark.parametrize("call, argument", [
    (lambda: elementary.sin(1e9), "x"), (lambda: elementary.power(-1.0, 0.5), "x"),
    (lambda: elementary.ipow(2.0, -1), "k"), (lambda: elementary.ipow(2.0, 1.5), "k"),
    (lambda: elementary.ceil_log2(0.0), "x"), (lambda: elementary.geomspace(0.0, 1.0), "start, stop"),
    (lambda: elementary.exp(1j), "x"), (lambda: _libm.rounding({"EHLIB_ROUNDING": "fast"}),
                                        "EHLIB_ROUNDING")])
def test_a_wrong_argument_is_named(call, argument):
    with pytest.raises(ValueError) as info:
        call()
    assert str(info.value).startswith(argument + ":"), str(info.value)


_PROBE = """
import json, sys
import numpy as np
from ehlib import _libm
x = np.r_[np.linspace(-30, 30, 4001), 0.0, 1.0]
out = {"sin": _libm.sin(x), "cos": _libm.cos(x), "exp": _libm.exp(x), "tanh": _libm.tanh(x),
       "log": _libm.log(np.abs(x) + 1e-9), "atan2": _libm.arctan2(x, x[::-1]),
       "tanh1": np.array([_libm.tanh1(v) for v in x[::97]])}
print(json.dumps({k: v.tolist() for k, v in out.items()}))
"""


def _probe(env):
    done = subprocess.run([sys.executable, "-c", _PROBE], env=dict(os.environ, **env),
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-2000:]
    return {k: np.array(v) for k, v in json.loads(done.stdout.splitlines()[-1]).items()}


@pytest.fixture(scope="module")
def exact():
    return _probe({"EHLIB_ROUNDING": "exact"})


def test_compiled_and_plain_python_give_the_same_bits(exact):
    plain = _probe({"EHLIB_ROUNDING": "exact", "NUMBA_DISABLE_JIT": "1"})
    for name in exact:
        assert np.array_equal(exact[name], plain[name]), name


def test_the_perturbation_moves_every_inexact_result_one_ulp_on_a_fixed_pattern(exact):
    moved = _probe({"EHLIB_ROUNDING": "perturbed"})
    again = _probe({"EHLIB_ROUNDING": "perturbed", "NUMBA_DISABLE_JIT": "1"})
    for name in exact:
        assert np.array_equal(moved[name], again[name]), name      # deterministic
        a, b = exact[name], moved[name]
        kept = (a == 0) | (np.abs(a) == 1)
        assert np.array_equal(a[kept], b[kept]), name              # exact results kept
        steps = (b[~kept] - a[~kept]) / np.spacing(np.abs(a[~kept]))
        assert np.all(np.abs(steps) == 1), name                     # one ulp each
        up = np.mean(steps > 0)
        assert 0.3 < up < 0.7, (name, up)                           # both ways
