"""ehlib's own elementary functions: the same bits on every machine.

numpy computes ``exp``, ``log``, powers, ``arctan``, ``tanh`` and the modulus of a complex number
with code chosen for the CPU it runs on: its own AVX-512 kernels where the CPU has them, else the
C library's functions, whose x86-64 builds pick other variants again with and without FMA (even
``sin``, ``cos`` and a Python float's ``x ** 2`` go to them). Their last bits differ from one
machine to the next. On the rig a last bit can move an encoder reading across its 0.6 µm step,
after which the run follows another noise path: a seed's numbers would be another draw on
another machine. So ehlib's numeric path computes every elementary function here, from IEEE
754's basic operations alone (``+ - * /``, ``floor`` and exact scalings by powers of two), which
are correctly rounded, so the same, on every conforming machine: nothing here depends on the
CPU, its vector width or the C library. numba compiles them without ``fastmath`` (no fused
multiply-add, no reassociation), and the same source runs as plain Python without numba.

The algorithms and their polynomials are fdlibm's (Sun Microsystems' freely distributable
libm, 1993: "Developed at SunPro, a Sun Microsystems, Inc. business. Permission to use, copy,
modify, and distribute this software is freely granted, provided that this notice is
preserved."), written anew for arrays; each is within about one unit in the last place (ulp)
of the true value (``tests/test_libm.py`` measures it against the C library). ``sin`` and
``cos`` reduce their argument by pi/2 in five pieces, exact for ``|x| < 2**26 pi/2`` (about
1e8); a larger finite argument is refused (ValueError naming it).

**The rounding perturbation.** With ``EHLIB_ROUNDING=perturbed`` in the environment when ehlib
is imported, every result of these functions that is not exact (0, +-1, infinite or NaN are
kept) is moved by one ulp, up or down on a fixed pattern of the argument's bits: another C
library or another CPU, on any machine, deterministic. ``make test`` executes the book under it
as its second floating-point configuration (``tests/reexecute.py``); the numba cache keeps the
perturbed functions in a folder of their own (:func:`ehlib._jit.cache_folder`).
``EHLIB_ROUNDING=exact`` (or unset) is the default; any other value is refused.
"""
from __future__ import annotations

import math
import os
from fractions import Fraction

import numpy as np

from ._jit import ROUNDING_VARIABLE, ROUNDINGS, jit, rounding

#: Read once, at import: compiled functions hold it as a constant.
PERTURBED = rounding() == "perturbed"

# --- constants -----------------------------------------------------------------------------

_TWO53 = 9007199254740992.0          # 2**53
_PI = Fraction("3.14159265358979323846264338327950288419716939937510582097494459230781640629")


def _pieces(value, count, bits):
    """``value`` (a Fraction > 0) as ``count`` floats of ``bits`` significant bits each (the
    last one rounded to a double), whose exact sum is ``value`` to about count * bits bits."""
    out, rest = [], value
    for i in range(count):
        if rest == 0:
            out.append(0.0)
            continue
        top = rest.numerator.bit_length() - rest.denominator.bit_length()
        if Fraction(2) ** top > abs(rest):
            top -= 1
        scale = Fraction(2) ** (bits - 1 - top)
        piece = Fraction(math.floor(rest * scale)) / scale if i < count - 1 else rest
        out.append(float(piece))
        rest -= Fraction(out[-1])
    return tuple(out)


#: pi/2 in five pieces: four of 27 bits (n * piece exact for |n| < 2**26) and the rest.
_PIO2_1, _PIO2_2, _PIO2_3, _PIO2_4, _PIO2_5 = _pieces(_PI / 2, 5, 27)
_INVPIO2 = 6.36619772367581382433e-01            # 2/pi
#: The largest argument of sin and cos: |n| < 2**26 multiples of pi/2.
TRIG_LIMIT = float(2 ** 26) * 1.5707963267948966

_S1, _S2, _S3 = -1.66666666666666324348e-01, 8.33333333332248946124e-03, -1.98412698298579493134e-04
_S4, _S5, _S6 = 2.75573137070700676789e-06, -2.50507602534068634195e-08, 1.58969099521155010221e-10
_C1, _C2, _C3 = 4.16666666666666019037e-02, -1.38888888888741095749e-03, 2.48015872894767294178e-05
_C4, _C5, _C6 = -2.75573143513906633035e-07, 2.08757232129817482790e-09, -1.13596475577881948265e-11

_LN2_HI, _LN2_LO = 6.93147180369123816490e-01, 1.90821492927058770002e-10
_INVLN2 = 1.44269504088896338700e+00
_P1, _P2, _P3 = 1.66666666666666019037e-01, -2.77777777770155933842e-03, 6.61375632143793436117e-05
_P4, _P5 = -1.65339022054652515390e-06, 4.13813679705723846039e-08
_EXP_OVER, _EXP_UNDER = 7.09782712893383973096e+02, -7.45133219101941108420e+02

_LG1, _LG2, _LG3 = 6.666666666666735130e-01, 3.999999999940941908e-01, 2.857142874366239149e-01
_LG4, _LG5, _LG6 = 2.222219843214978396e-01, 1.818357216161805012e-01, 1.531383769920937332e-01
_LG7 = 1.479819860511658591e-01
_SQRT_HALF = 0.70710678118654752440
_INVLN10 = 0.43429448190325182765                 # 1/ln(10)

_ATANHI = (4.63647609000806093515e-01, 7.85398163397448278999e-01, 9.82793723247329054082e-01,
           1.57079632679489655800e+00)
_ATANLO = (2.26987774529616870924e-17, 3.06161699786838301793e-17, 1.39033110312309984516e-17,
           6.12323399573676603587e-17)
_AT = (3.33333333333329318027e-01, -1.99999999998764832476e-01, 1.42857142725034663711e-01,
       -1.11111104054623557880e-01, 9.09088713343650656196e-02, -7.69187620504482999495e-02,
       6.66107313738753120669e-02, -5.83357013379057348645e-02, 4.97687799461593236017e-02,
       -3.65315727442169155270e-02, 1.62858201153657823623e-02)
_AT0, _AT1, _AT2, _AT3, _AT4, _AT5, _AT6, _AT7, _AT8, _AT9, _AT10 = _AT
_ATH0, _ATH1, _ATH2, _ATH3 = _ATANHI
_ATL0, _ATL1, _ATL2, _ATL3 = _ATANLO
_PI_HI, _PI_LO = 3.1415926535897931160e+00, 1.2246467991473531772e-16
_PIO2_HI = 1.5707963267948965580e+00


# --- the perturbation ------------------------------------------------------------------------

@jit
def _pattern(x):
    """0 or 1 from the bits of ``x``'s significand and exponent: a fixed, deterministic coin."""
    if not (x == x) or x == 0.0 or abs(x) == math.inf:
        return 0
    m, e = math.frexp(x)
    k = int(abs(m) * _TWO53) % 65521 + (e + 2000) * 7 + (1 if m < 0 else 0)
    return ((k * 40503) >> 5) & 1


@jit
def _ulp_step(r, up):
    """``r`` moved by one ulp, up (towards +inf) or down; kept where it is exact (0, +-1),
    infinite or NaN."""
    if not PERTURBED or not (r == r) or r == 0.0 or abs(r) == 1.0 or abs(r) == math.inf:
        return r
    m, e = math.frexp(r)
    u = math.ldexp(1.0, e - 53)
    towards_zero = (r > 0.0) != (up == 1)
    if towards_zero and abs(m) == 0.5:
        u = 0.5 * u
    if u == 0.0:
        return r
    return r + u if up == 1 else r - u


@jit
def _moved(r, x):
    return _ulp_step(r, _pattern(x))


@jit
def _moved2(r, y, x):
    return _ulp_step(r, (_pattern(y) + _pattern(x)) & 1)


# --- the scalar functions (compiled) ---------------------------------------------------------

@jit
def _reduce_pio2(x):
    """``(n, hi, lo)``: x = n pi/2 + (hi + lo), ``|hi + lo| <= pi/4`` about, for
    ``|x| < TRIG_LIMIT``."""
    fn = math.floor(x * _INVPIO2 + 0.5)
    hi = x - fn * _PIO2_1                     # exact (Sterbenz): fn * _PIO2_1 is exact
    lo = 0.0
    for piece in (_PIO2_2, _PIO2_3, _PIO2_4, _PIO2_5):
        w = fn * piece                        # exact but for the last piece
        s = hi - w                            # two-sum: s + err == hi - w exactly
        bb = s - hi
        err = (hi - (s - bb)) + (-w - bb)
        hi = s
        lo = lo + err
    y0 = hi + lo
    y1 = (hi - y0) + lo
    return int(fn) & 3, y0, y1


@jit
def _kernel_sin(x, y):
    z = x * x
    v = z * x
    r = _S2 + z * (_S3 + z * (_S4 + z * (_S5 + z * _S6)))
    return x - ((z * (0.5 * y - v * r) - y) - v * _S1)


@jit
def _kernel_cos(x, y):
    z = x * x
    r = z * (_C1 + z * (_C2 + z * (_C3 + z * (_C4 + z * (_C5 + z * _C6)))))
    ax = abs(x)
    if ax < 0.3:
        return 1.0 - (0.5 * z - (z * r - x * y))
    if ax > 0.78125:
        qx = 0.28125
    else:                                      # x/4 cut to its leading 21 bits (exact)
        m, e = math.frexp(0.25 * ax)
        qx = math.ldexp(math.floor(m * 2097152.0) / 2097152.0, e)
    hz = 0.5 * z - qx
    a = 1.0 - qx
    return a - (hz - (z * r - x * y))


@jit
def _sincos1(x):
    """(sin x, cos x) of a finite x, ``|x| < TRIG_LIMIT``, unperturbed."""
    if abs(x) < 0.7853981633974483:
        return _kernel_sin(x, 0.0), _kernel_cos(x, 0.0)
    n, y0, y1 = _reduce_pio2(x)
    s, c = _kernel_sin(y0, y1), _kernel_cos(y0, y1)
    if n == 0:
        return s, c
    if n == 1:
        return c, -s
    if n == 2:
        return -s, -c
    return -c, s


@jit
def sin1(x):
    """sin(x) of one float (NaN for an infinite or NaN x)."""
    if not (abs(x) <= TRIG_LIMIT):
        return math.nan
    return _moved(_sincos1(x)[0], x)


@jit
def cos1(x):
    """cos(x) of one float (NaN for an infinite or NaN x)."""
    if not (abs(x) <= TRIG_LIMIT):
        return math.nan
    return _moved(_sincos1(x)[1], x)


@jit
def _exp1(x):
    if not (x == x):
        return x
    if x > _EXP_OVER:
        return math.inf
    if x < _EXP_UNDER:
        return 0.0
    if abs(x) < 3.725290298461914e-09:         # 2**-28: exp(x) = 1 + x to the last bit
        return 1.0 + x
    k = math.floor(x * _INVLN2 + 0.5)
    hi = x - k * _LN2_HI
    lo = k * _LN2_LO
    r = hi - lo
    t = r * r
    c = r - t * (_P1 + t * (_P2 + t * (_P3 + t * (_P4 + t * _P5))))
    y = 1.0 - ((lo - (r * c) / (2.0 - c)) - hi)
    return math.ldexp(y, int(k))


@jit
def exp1(x):
    """exp(x) of one float."""
    return _moved(_exp1(x), x)


@jit
def _log1(x):
    if not (x > 0.0):
        return -math.inf if x == 0.0 else math.nan
    if x == math.inf:
        return x
    m, k = math.frexp(x)                      # x = m 2**k, 0.5 <= m < 1
    if m < _SQRT_HALF:
        m = 2.0 * m
        k = k - 1
    f = m - 1.0                               # exact: sqrt(1/2) <= m < sqrt(2)
    s = f / (2.0 + f)
    z = s * s
    w = z * z
    t1 = w * (_LG2 + w * (_LG4 + w * _LG6))
    t2 = z * (_LG1 + w * (_LG3 + w * (_LG5 + w * _LG7)))
    big_r = t2 + t1
    hfsq = 0.5 * f * f
    dk = float(k)
    return dk * _LN2_HI - ((hfsq - (s * (hfsq + big_r) + dk * _LN2_LO)) - f)


@jit
def log1(x):
    """Natural log of one float (-inf at 0, NaN below)."""
    return _moved(_log1(x), x)


_Q1, _Q2, _Q3 = -3.33333333333331316428e-02, 1.58730158725481460165e-03, -7.93650757867487942473e-05
_Q4, _Q5 = 4.00821782732936239552e-06, -2.01099218183624371326e-07


@jit
def _expm11(x):
    """exp(x) - 1 (fdlibm's s_expm1.c)."""
    if not (x == x):
        return x
    if x > _EXP_OVER:
        return math.inf
    if x < -38.816242111356935:               # below -56 ln 2: -1 to the last bit
        return -1.0
    ax = abs(x)
    k = 0
    c = 0.0
    if ax > 0.34657359027997264:              # 0.5 ln 2: reduce
        if ax < 1.0397207708399179:           # 1.5 ln 2
            if x > 0.0:
                hi = x - _LN2_HI
                lo = _LN2_LO
                k = 1
            else:
                hi = x + _LN2_HI
                lo = -_LN2_LO
                k = -1
        else:
            k = int(_INVLN2 * x + (-0.5 if x < 0.0 else 0.5))
            t = float(k)
            hi = x - t * _LN2_HI
            lo = t * _LN2_LO
        x = hi - lo
        c = (hi - x) - lo
    elif ax < 5.551115123125783e-17:          # 2**-54
        return x
    hfx = 0.5 * x
    hxs = x * hfx
    r1 = 1.0 + hxs * (_Q1 + hxs * (_Q2 + hxs * (_Q3 + hxs * (_Q4 + hxs * _Q5))))
    t = 3.0 - r1 * hfx
    e = hxs * ((r1 - t) / (6.0 - x * t))
    if k == 0:
        return x - (x * e - hxs)
    e = x * (e - c) - c
    e = e - hxs
    if k == -1:
        return 0.5 * (x - e) - 0.5
    if k == 1:
        if x < -0.25:
            return -2.0 * (e - (x + 0.5))
        return 1.0 + 2.0 * (x - e)
    if k <= -2 or k > 56:
        y = 1.0 - (e - x)
        return math.ldexp(y, k) - 1.0
    if k < 20:
        t = 1.0 - math.ldexp(1.0, -k)           # exact
        y = t - (e - x)
    else:
        t = math.ldexp(1.0, -k)
        y = x - (e + t)
        y = y + 1.0
    return math.ldexp(y, k)


@jit
def expm11(x):
    """exp(x) - 1 of one float, accurate near 0."""
    return _moved(_expm11(x), x)


@jit
def _tanh1(x):
    if not (x == x):
        return x
    ax = abs(x)
    if ax >= 22.0:
        z = 1.0
    elif ax < 2.7755575615628914e-17:          # 2**-55
        return x
    elif ax >= 1.0:
        z = 1.0 - 2.0 / (_expm11(2.0 * ax) + 2.0)
    else:
        t = _expm11(-2.0 * ax)
        z = -t / (t + 2.0)
    return z if x >= 0.0 else -z


@jit
def tanh1(x):
    """tanh(x) of one float (the rig's Coulomb friction law)."""
    return _moved(_tanh1(x), x)


@jit
def _atan1(x):
    if not (x == x):
        return x
    ax = abs(x)
    if ax >= 7.378697629483821e+19:            # 2**66: +-pi/2
        z = _ATH3 + _ATL3
        return z if x > 0.0 else -z
    if ax < 0.4375:
        if ax < 3.725290298461914e-09:          # 2**-28
            return x
        ident = -1
        t = x
    else:
        if ax < 1.1875:
            if ax < 0.6875:
                ident = 0
                t = (2.0 * ax - 1.0) / (2.0 + ax)
            else:
                ident = 1
                t = (ax - 1.0) / (ax + 1.0)
        else:
            if ax < 2.4375:
                ident = 2
                t = (ax - 1.5) / (1.0 + 1.5 * ax)
            else:
                ident = 3
                t = -1.0 / ax
    z = t * t
    w = z * z
    s1 = z * (_AT0 + w * (_AT2 + w * (_AT4 + w * (_AT6 + w * (_AT8 + w * _AT10)))))
    s2 = w * (_AT1 + w * (_AT3 + w * (_AT5 + w * (_AT7 + w * _AT9))))
    if ident < 0:
        return t - t * (s1 + s2)
    if ident == 0:
        hi, lo = _ATH0, _ATL0
    elif ident == 1:
        hi, lo = _ATH1, _ATL1
    elif ident == 2:
        hi, lo = _ATH2, _ATL2
    else:
        hi, lo = _ATH3, _ATL3
    z = hi - ((t * (s1 + s2) - lo) - t)
    return z if x > 0.0 else -z


@jit
def _atan21(y, x):
    if not (x == x) or not (y == y):
        return x + y
    if x == 1.0:
        return _atan1(y)
    y_neg = y < 0.0 or (y == 0.0 and math.copysign(1.0, y) < 0.0)
    x_neg = x < 0.0 or (x == 0.0 and math.copysign(1.0, x) < 0.0)
    if y == 0.0:
        if not x_neg:
            return y                                   # +-0
        return -_PI_HI if y_neg else _PI_HI
    if x == 0.0:
        return -_PIO2_HI if y_neg else _PIO2_HI
    if abs(x) == math.inf:
        if abs(y) == math.inf:
            z = 0.25 * _PI_HI if not x_neg else 0.75 * _PI_HI
        else:
            z = 0.0 if not x_neg else _PI_HI
        return -z if y_neg else z
    if abs(y) == math.inf:
        return -_PIO2_HI if y_neg else _PIO2_HI
    k = math.frexp(y)[1] - math.frexp(x)[1]
    if k > 60:
        z = _PIO2_HI + 0.5 * _PI_LO
    elif x_neg and k < -60:
        z = 0.0
    else:
        z = _atan1(abs(y / x))
    if not x_neg:
        return -z if y_neg else z
    if not y_neg:
        return _PI_HI - (z - _PI_LO)
    return (z - _PI_LO) - _PI_HI


@jit
def atan21(y, x):
    """The angle of the point (x, y), in (-pi, pi], of two floats."""
    return _moved2(_atan21(y, x), y, x)


# --- arrays ----------------------------------------------------------------------------------

@jit
def _map_sin(x, out):
    for i in range(x.size):
        out[i] = sin1(x[i])


@jit
def _map_cos(x, out):
    for i in range(x.size):
        out[i] = cos1(x[i])


@jit
def _map_exp(x, out):
    for i in range(x.size):
        out[i] = exp1(x[i])


@jit
def _map_log(x, out):
    for i in range(x.size):
        out[i] = log1(x[i])


@jit
def _map_expm1(x, out):
    for i in range(x.size):
        out[i] = expm11(x[i])


@jit
def _map_tanh(x, out):
    for i in range(x.size):
        out[i] = tanh1(x[i])


@jit
def _map_atan2(y, x, out):
    for i in range(x.size):
        out[i] = atan21(y[i], x[i])


def _real(x, name="x"):
    """``x`` as a flat float64 array, its shape, and whether it was a scalar; a complex ``x``
    is refused (ValueError naming it)."""
    a = np.asarray(x)
    if np.iscomplexobj(a):
        raise ValueError(f"{name}: expected real values, got complex (use cexp, cabs, angle)")
    a = np.asarray(a, dtype=np.float64, order="C")
    return a.reshape(-1).copy(), a.shape, a.ndim == 0 and not isinstance(x, np.ndarray)


def _apply(kernel, x, name="x"):
    flat, shape, scalar = _real(x, name)
    out = np.empty_like(flat)
    kernel(flat, out)
    out = out.reshape(shape)
    return float(out) if scalar else out


def _check_trig(x):
    flat = np.asarray(x, dtype=float).reshape(-1)
    big = np.isfinite(flat) & (np.abs(flat) > TRIG_LIMIT)
    if np.any(big):
        raise ValueError(f"x: sin and cos reduce |x| < {TRIG_LIMIT:.4g} exactly, got "
                         f"{flat[big][0]!r}: reduce the argument first (e.g. a phase modulo one "
                         f"period)")


def sin(x):
    """sin(x), elementwise (a float for a scalar x): the same bits on every machine."""
    _check_trig(x)
    return _apply(_map_sin, x)


def cos(x):
    """cos(x), elementwise (a float for a scalar x): the same bits on every machine."""
    _check_trig(x)
    return _apply(_map_cos, x)


def exp(x):
    """exp(x), elementwise (a float for a scalar x): the same bits on every machine."""
    return _apply(_map_exp, x)


def log(x):
    """Natural logarithm, elementwise: -inf at 0, NaN below; the same bits on every machine."""
    return _apply(_map_log, x)


def log10(x):
    """Base-10 logarithm, elementwise: ``log(x) / ln 10`` (within about two ulps)."""
    return _scale(log(x), _INVLN10)


def expm1(x):
    """exp(x) - 1, elementwise, accurate near 0: the same bits on every machine."""
    return _apply(_map_expm1, x)


def tanh(x):
    """tanh(x), elementwise: the same bits on every machine."""
    return _apply(_map_tanh, x)


def arctan2(y, x):
    """The angle of the points (x, y), elementwise, in (-pi, pi]: the same bits everywhere."""
    y_flat, y_shape, y_scalar = _real(y, "y")
    x_flat, x_shape, x_scalar = _real(x, "x")
    shape = np.broadcast_shapes(y_shape, x_shape)
    yb = np.ascontiguousarray(np.broadcast_to(y_flat.reshape(y_shape), shape)).reshape(-1)
    xb = np.ascontiguousarray(np.broadcast_to(x_flat.reshape(x_shape), shape)).reshape(-1)
    out = np.empty_like(xb)
    _map_atan2(yb, xb, out)
    out = out.reshape(shape)
    return float(out) if (y_scalar and x_scalar) else out


def _scale(value, factor):
    return float(value * factor) if isinstance(value, float) else value * factor


def power(x, p):
    """``x ** p`` for x > 0 (elementwise): ``exp(p log x)``, the same bits on every machine
    (relative error about ``|p log x|`` ulps). x <= 0 is refused (ValueError naming it); for whole
    powers use :func:`ipow`, for ``p = 1/2`` ``np.sqrt``."""
    a = np.asarray(x, dtype=float)
    if np.any(~(a > 0)):
        raise ValueError(f"x: power needs x > 0, got {a[~(a > 0)].reshape(-1)[0]!r}")
    result = exp(np.multiply(p, log(a)))
    return float(result) if np.ndim(result) == 0 and not isinstance(x, np.ndarray) else result


def ipow(x, k):
    """``x ** k`` for a whole k >= 0 by repeated squaring (``np.multiply`` only): exact where
    the product is, and the same bits on every machine."""
    if isinstance(k, bool) or int(k) != k or k < 0:
        raise ValueError(f"k: expected a whole number >= 0, got {k!r}")
    k = int(k)
    result = np.ones_like(np.asarray(x, dtype=float)) if k == 0 else None
    base = np.asarray(x, dtype=float)
    while k:
        if k & 1:
            result = base if result is None else result * base
        k >>= 1
        if k:
            base = base * base
    return float(result) if np.ndim(result) == 0 and not isinstance(x, np.ndarray) else result


def cabs(z):
    """``|z|`` of complex values, elementwise: ``sqrt(re^2 + im^2)`` (scaled where that would
    overflow or underflow), the same bits on every machine (numpy's ``abs`` of a complex number
    is the C library's ``hypot``)."""
    z = np.asarray(z)
    re, im = np.real(z).astype(float), np.imag(z).astype(float)
    big = np.maximum(np.abs(re), np.abs(im))
    with np.errstate(over="ignore", under="ignore"):
        plain = np.sqrt(re * re + im * im)
    extreme = (big > 1e150) | ((big < 1e-150) & (big > 0))
    if np.any(extreme):
        safe = np.where(big > 0, big, 1.0)
        scaled = big * np.sqrt(np.square(re / safe) + np.square(im / safe))
        plain = np.where(extreme, scaled, plain)
    return float(plain) if plain.ndim == 0 else plain


def angle(z):
    """The argument of complex values, elementwise, in (-pi, pi]: :func:`arctan2` of their parts."""
    z = np.asarray(z)
    return arctan2(np.imag(z).astype(float), np.real(z).astype(float))


def cexp(z):
    """exp(z) of complex values, elementwise: ``exp(re) (cos im + i sin im)``."""
    z = np.asarray(z)
    re, im = np.real(z).astype(float), np.imag(z).astype(float)
    size = exp(re)
    out = size * cos(im) + 1j * (size * sin(im))
    return complex(out) if np.ndim(out) == 0 else out


def unit_circle(w):
    """``exp(1j w)`` of real frequencies ``w`` (rad/sample), elementwise: cos w + i sin w."""
    return cexp(1j * np.asarray(w, dtype=float))


def cpower(z, p):
    """``z ** p`` of complex values (principal branch) for a real ``p``:
    ``|z|^p (cos p angle z + i sin p angle z)``; 0 ** p is 0 for p > 0."""
    z = np.asarray(z, dtype=complex)
    size = cabs(z)
    phase = np.multiply(p, angle(z))
    mag = np.where(size > 0, exp(np.multiply(p, log(np.where(size > 0, size, 1.0)))), 0.0)
    out = mag * cos(phase) + 1j * (mag * sin(phase))
    return complex(out) if np.ndim(out) == 0 else out


def geomspace(start, stop, num=50):
    """``num`` points from ``start`` to ``stop`` (both > 0), evenly spaced in log: ``exp`` of
    ``np.linspace`` of the logs, the ends exact."""
    if not (start > 0 and stop > 0):
        raise ValueError(f"start, stop: expected both > 0, got {start!r}, {stop!r}")
    out = exp(np.linspace(log(float(start)), log(float(stop)), int(num)))
    if out.size:
        out[0], out[-1] = float(start), float(stop)
    return out


def ceil_log2(x):
    """ceil(log2 x) of x > 0, exactly (from the bits, no logarithm)."""
    x = float(x)
    if not x > 0 or not math.isfinite(x):
        raise ValueError(f"x: expected a finite x > 0, got {x!r}")
    m, e = math.frexp(x)
    return e - 1 if m == 0.5 else e
