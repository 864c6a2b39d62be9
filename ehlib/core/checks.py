"""Argument checks of the public API: one error, whose message starts with the argument it names.

Each function returns the value as the code uses it (a Python ``int`` or ``float``) or raises a
``ValueError`` starting with ``name:``. Integers are ``int`` or numpy integers, or floats with an
integral value (``3.0``); ``True`` and ``False`` are not numbers here, nor are strings.
"""
from __future__ import annotations

import math
import numbers


def _is_number(value):
    return isinstance(value, numbers.Real) and not isinstance(value, bool) \
        and type(value).__name__ != "bool_"


def integer(name, value, low=None, high=None):
    """``value`` as an ``int``, checked to lie in ``low .. high`` (either bound optional).

    Parameters
    ----------
    name : str
        The argument's name, which the message starts with.
    value : int, numpy integer or integral float
        The argument.
    low, high : int, optional
        Inclusive bounds.

    Returns
    -------
    int
        The value.

    Raises
    ------
    ValueError
        ``value`` not an integer, or out of range.

    Examples
    --------
    >>> import numpy as np
    >>> from ehlib.core.checks import integer
    >>> integer("order", np.int64(4), low=0)
    4
    >>> integer("order", 2.5)
    Traceback (most recent call last):
    ...
    ValueError: order: must be an integer, got 2.5
    >>> integer("order", -1, low=0)
    Traceback (most recent call last):
    ...
    ValueError: order: must be an integer >= 0, got -1
    """
    if low is not None and high is not None:
        bound = f" in {low}..{high}"
    elif low is not None:
        bound = f" >= {low}"
    else:
        bound = "" if high is None else f" <= {high}"
    if not _is_number(value) or not math.isfinite(float(value)) or int(value) != value:
        raise ValueError(f"{name}: must be an integer{bound}, got {_shown(value)}")
    value = int(value)
    if (low is not None and value < low) or (high is not None and value > high):
        raise ValueError(f"{name}: must be an integer{bound}, got {value}")
    return value


def _shown(value):
    """``value`` as a message shows it: a string quoted, a number as it prints."""
    return repr(value) if isinstance(value, str) else str(value)


def number(name, value, low=None, high=None, low_open=False, high_open=False):
    """``value`` as a finite ``float`` within the bounds given (closed unless ``*_open``).

    Parameters
    ----------
    name : str
        The argument's name.
    value : real number
        The argument.
    low, high : float, optional
        Bounds.
    low_open, high_open : bool, optional
        Exclude the bound itself.

    Returns
    -------
    float
        The value.

    Raises
    ------
    ValueError
        ``value`` not a finite real number, or out of its bounds.

    Examples
    --------
    >>> from ehlib.core.checks import number
    >>> number("margin", 0.02, low=0, high=1, high_open=True)
    0.02
    >>> number("margin", float("nan"))
    Traceback (most recent call last):
    ...
    ValueError: margin: must be a finite number, got nan
    """
    if not _is_number(value) or not math.isfinite(float(value)):
        raise ValueError(f"{name}: must be a finite number, got {_shown(value)}")
    value = float(value)
    below = low is not None and (value <= low if low_open else value < low)
    above = high is not None and (value >= high if high_open else value > high)
    if below or above:
        left = "-inf" if low is None else f"{low:g}"
        right = "inf" if high is None else f"{high:g}"
        interval = (("(" if low_open or low is None else "[") + f"{left}, {right}"
                    + (")" if high_open or high is None else "]"))
        raise ValueError(f"{name}: must lie in {interval}, got {value:g}")
    return value


def instance(name, value, kinds, hint=""):
    """``value`` unchanged if it is an instance of ``kinds`` (a class or a tuple of classes).

    Parameters
    ----------
    name : str
        The argument's name.
    value : object
        The argument.
    kinds : type or tuple of type
        What it must be.
    hint : str, optional
        What to do instead, appended to the message.

    Returns
    -------
    object
        ``value``.

    Raises
    ------
    ValueError
        ``value`` of another type.

    Examples
    --------
    >>> from ehlib.core.checks import instance
    >>> instance("label", "x", str)
    'x'
    >>> instance("label", 3, str, hint="give a name")
    Traceback (most recent call last):
    ...
    ValueError: label: expected a str, got int (give a name)
    """
    kinds = kinds if isinstance(kinds, tuple) else (kinds,)
    if not isinstance(value, kinds):
        expected = " or ".join(k.__name__ for k in kinds)
        article = "an" if expected[0].lower() in "aeiou" else "a"
        raise ValueError(f"{name}: expected {article} {expected}, got {type(value).__name__}"
                         + (f" ({hint})" if hint else ""))
    return value


def callable_(name, value):
    """``value`` unchanged if it can be called.

    Parameters
    ----------
    name : str
        The argument's name.
    value : object
        The argument.

    Returns
    -------
    callable
        ``value``.

    Raises
    ------
    ValueError
        ``value`` not callable.

    Examples
    --------
    >>> from ehlib.core.checks import callable_
    >>> callable_("advance", None)
    Traceback (most recent call last):
    ...
    ValueError: advance: expected a function, got NoneType
    """
    if not callable(value):
        raise ValueError(f"{name}: expected a function, got {type(value).__name__}")
    return value
