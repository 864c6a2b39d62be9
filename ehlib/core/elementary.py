"""The elementary functions ehlib computes with, the same bits on every machine (they are those of
:mod:`ehlib._libm`, which the rig uses too): for a notebook or your own code that must give the
same numbers on another CPU.

numpy's ``exp``, ``log``, powers, ``arctan``, ``tanh`` and complex ``abs`` (and, through the C
library, ``sin`` and ``cos``) round differently from one CPU to the next; these are built from
IEEE 754's basic operations only (:mod:`ehlib._libm` says how, and how ``EHLIB_ROUNDING=perturbed``
moves them by one ulp to stand for another machine).

>>> from ehlib.core import elementary
>>> elementary.ipow(elementary.sin(0.5), 4) == elementary.sin(0.5) ** 2 * elementary.sin(0.5) ** 2
True
>>> round(elementary.cabs(3 + 4j), 12), round(elementary.exp(1.0), 12)
(5.0, 2.718281828459)
"""
from .._libm import (angle, arctan2, cabs, ceil_log2, cexp, cos, cpower, exp, expm1, geomspace,
                     ipow, log, log10, power, sin, tanh, unit_circle)

__all__ = ["sin", "cos", "exp", "expm1", "log", "log10", "tanh", "arctan2", "power", "ipow",
           "cabs", "angle", "cexp", "cpower", "unit_circle", "ceil_log2", "geomspace"]
