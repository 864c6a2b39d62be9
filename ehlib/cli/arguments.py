"""What the commands share: argument types that refuse bad values with a usage error, and the
run of a command whose errors in the arguments or the files given are messages (exit status 2),
never a traceback."""
from __future__ import annotations

import argparse
import sys
import warnings


def integer_or_auto(text):
    """``auto`` or a whole number >= 0 (an argparse type)."""
    if text == "auto":
        return text
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer >= 0 or auto, got {text!r}") \
            from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"expected an integer >= 0 or auto, got {text!r}")
    return value


def units(text):
    """``IN,OUT``: the input's and the output's units (an argparse type)."""
    parts = [p.strip() for p in text.split(",")]
    if len(parts) != 2 or not all(parts):
        raise argparse.ArgumentTypeError(f"expected IN,OUT (e.g. V,m), got {text!r}")
    return tuple(parts)


def joined_bounds(argv):
    """``--bounds LO,HI`` as ``--bounds=LO,HI``: argparse takes a value that starts with "-"
    and is not a plain number ("-1,2") for an option, so negative bounds would need the "="."""
    out, k = [], 0
    while k < len(argv):
        if argv[k] == "--bounds" and k + 1 < len(argv) and argv[k + 1].startswith("-") \
                and "," in argv[k + 1]:
            out.append(f"--bounds={argv[k + 1]}")
            k += 2
            continue
        out.append(argv[k])
        k += 1
    return out


def bounds(text):
    """``LO,HI`` with LO < HI (an argparse type)."""
    try:
        low, high = (float(p) for p in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected LO,HI (two numbers), got {text!r}") from None
    if not low < high:
        raise argparse.ArgumentTypeError(f"expected LO < HI, got {text!r}")
    return low, high


def speed_bands(text):
    """``LO:HI,LO:HI,...``: speed bands in revolutions a second (an argparse type), each LO < HI:
    ``[(lo, hi), ...]``."""
    out = []
    for part in text.split(","):
        lo, _, hi = part.partition(":")
        try:
            low, high = float(lo), float(hi)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected LO:HI,LO:HI,... (speeds), got "
                                             f"{text!r}") from None
        if not 0 < low < high:
            raise argparse.ArgumentTypeError(f"expected 0 < LO < HI in each band, got {part!r}")
        out.append((low, high))
    return out


def member(text):
    """``SPEED=CTRL.json``: a family's member (an argparse type): ``(speed, path)``."""
    speed, _, path = text.partition("=")
    try:
        value = float(speed)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected SPEED=CTRL.json, got {text!r}") from None
    if not path or not value > 0:
        raise argparse.ArgumentTypeError(f"expected SPEED=CTRL.json with a speed > 0, got "
                                         f"{text!r}")
    return value, path


def reported(func, args):
    """``func(args)``'s exit status, with every warning it raised printed as ``warning: ...`` and
    an error in the arguments or the files given (a ``ValueError`` or ``OSError``) printed as
    ``error: ...`` with exit status 2, never a traceback."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            status = func(args)
        except (ValueError, OSError) as exc:
            status = 2
            error = exc
        else:
            error = None
    for w in caught:
        print(f"warning: {w.message}", file=sys.stderr)
    if error is not None:
        print(f"error: {error}", file=sys.stderr)
    return status
