"""How a real-time target holds a controller's numbers: fixed-point tables, sums in a fixed order.

A controller designed on a workstation is downloaded to the rig's real-time computer as tables of
numbers in a finite word length and run there with its own arithmetic. This module is that step
for the book's controllers (the repetitive controller of eq. (15) and its feedforward, the
learning gains): it makes the rig run the very same controller on every machine. Another CPU's
linear algebra computes the design with last-bit differences; stored on a grid much coarser than
those (:func:`quantised`) they give the same numbers except in rare ties, and sums taken in a fixed
order give the same inputs. Without it a last-bit difference in an input can move one encoder reading
across its 0.6 µm step, and the run follows another noise path from there.
"""
from __future__ import annotations

import math

import numpy as np

from .._jit import jit
from .._libm import ceil_log2


#: Fractional bits of a stored table below its full scale: a resolution of 2^-20 (1e-6) of the
#: table's largest entry, far below what identification can resolve, and far above the last-bit
#: differences of another CPU's linear algebra (measured on the learning gain of seed 0: at most
#: 2e-14 of its largest entry), which then fall on the same grid point except in rare ties.
TABLE_BITS = 20


def quantised(x, bits=TABLE_BITS):
    """``x`` as a real-time target stores a table (a controller's weights, gains or feedforward).

    Fixed point with ``bits`` fractional bits below the table's full scale, the power of two at
    or above its largest magnitude; an all-zero table stays zero.

    Parameters
    ----------
    x : array_like
        The table, finite.
    bits : int, optional
        Fractional bits below the full scale (default :data:`TABLE_BITS`).

    Returns
    -------
    numpy.ndarray
        The stored table, as float64, of the shape of ``x``.

    Raises
    ------
    ValueError
        ``x`` not finite.

    Examples
    --------
    >>> import numpy as np
    >>> from ehlib.core.fixed_point import quantised
    >>> quantised(np.array([0.75, 0.1, -0.3]), bits=4)     # full scale 1, steps of 1/16
    array([ 0.75  ,  0.125 , -0.3125])
    """
    x = np.asarray(x, dtype=float)
    if not np.all(np.isfinite(x)):
        raise ValueError("x: a stored table must be finite")
    peak = float(np.max(np.abs(x))) if x.size else 0.0
    if peak == 0.0:
        return x.copy()
    step = math.ldexp(1.0, ceil_log2(peak) - int(bits))
    return np.round(x / step) * step


def rowwise_dot(a, b):
    """Row-wise sums ``sum_l a[:, l] b[:, l]`` of two (n, m) arrays, accumulated left to right:
    the same additions in the same order on every machine (a BLAS or SIMD dot product may sum in
    an order that depends on the CPU)."""
    a = np.ascontiguousarray(a, dtype=float)
    b = np.ascontiguousarray(b, dtype=float)
    if a.shape != b.shape or a.ndim != 2:
        raise ValueError(f"a, b: expected two (n, m) arrays of one shape, got {a.shape}, {b.shape}")
    return _rowwise_dot(a, b)


def matvec(A, x):
    """``A @ x`` for a matrix (n, m) and a vector (m,), each row accumulated left to right (see
    :func:`rowwise_dot`)."""
    A = np.ascontiguousarray(A, dtype=float)
    x = np.ascontiguousarray(x, dtype=float)
    if A.ndim != 2 or x.shape != (A.shape[1],):
        raise ValueError(f"A, x: expected (n, m) and (m,), got {A.shape}, {x.shape}")
    return _matvec(A, x)


@jit
def _rowwise_dot(a, b):
    n, m = a.shape
    out = np.empty(n)
    for i in range(n):
        acc = a[i, 0] * b[i, 0]
        for col in range(1, m):
            acc = acc + a[i, col] * b[i, col]
        out[i] = acc
    return out


@jit
def _matvec(A, x):
    n, m = A.shape
    out = np.empty(n)
    for i in range(n):
        acc = A[i, 0] * x[0]
        for col in range(1, m):
            acc = acc + A[i, col] * x[col]
        out[i] = acc
    return out
