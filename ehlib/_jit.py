"""Optional compilation: ``jit(f)`` is ``numba.njit(f)`` when numba is installed, else ``f``.

numba is there only for speed (the rig loop runs per sample at 20 kHz integration); the very same
source runs as plain Python without it, or with ``NUMBA_DISABLE_JIT=1``, which a test uses.

Compiled code is cached on disk, in a folder of its own named by a hash of every source file of
the package (:func:`source_fingerprint`): numba's own cache notices an edit of the file that
defines a function, but not of the functions it calls in other files (the rig loop would keep
running old physics), so an edit anywhere in ehlib starts a new folder and everything compiles
afresh. The folder is ``$EHLIB_NUMBA_CACHE/<hash>`` (default ``~/.cache/ehlib/numba/<hash>``,
under ``$XDG_CACHE_HOME`` when that is set); ``EHLIB_NUMBA_CACHE=off`` compiles in every process,
as without a cache. numba refuses a cached entry compiled for another CPU, and writes each entry
atomically, so processes may share the folder.

The rounding (``EHLIB_ROUNDING``, :mod:`ehlib._libm`: "exact", the default, or "perturbed", one
ulp moved on a fixed pattern) is part of the folder's name, ``<hash>-perturbed`` for the second:
compiled functions hold it as a constant, so each rounding keeps its own.
"""
import functools
import hashlib
import os
import pathlib

try:
    import numba
except ImportError:  # pragma: no cover - exercised where numba is absent
    numba = None

PACKAGE = pathlib.Path(__file__).resolve().parent
#: The files whose content names the cache folder: every source of the package.
SOURCE_SUFFIXES = (".py", ".c", ".h")


@functools.cache
def source_fingerprint():
    """16 hexadecimal digits of a SHA-256 over the package's source files (their paths within
    the package and their bytes, in sorted order): any edit gives another fingerprint."""
    digest = hashlib.sha256()
    for path in sorted(p for p in PACKAGE.rglob("*") if p.suffix in SOURCE_SUFFIXES
                       and "__pycache__" not in p.parts):
        digest.update(path.relative_to(PACKAGE).as_posix().encode() + b"\0")
        digest.update(path.read_bytes() + b"\0")
    return digest.hexdigest()[:16]


#: The environment variable that chooses the rounding of ehlib's elementary functions.
ROUNDING_VARIABLE = "EHLIB_ROUNDING"
ROUNDINGS = ("exact", "perturbed")


def rounding(environ=None):
    """The rounding chosen by ``EHLIB_ROUNDING`` ("exact" when unset or empty); a ``ValueError``
    naming the variable for any other value."""
    environ = os.environ if environ is None else environ
    value = environ.get(ROUNDING_VARIABLE, "").strip().lower() or "exact"
    if value not in ROUNDINGS:
        raise ValueError(f"{ROUNDING_VARIABLE}: expected one of {', '.join(ROUNDINGS)}, got "
                         f"{environ.get(ROUNDING_VARIABLE)!r}")
    return value


def cache_folder():
    """The folder compiled functions are cached in (module docstring), or None when the cache
    is off (``EHLIB_NUMBA_CACHE=off``)."""
    root = os.environ.get("EHLIB_NUMBA_CACHE", "")
    if root.strip().lower() == "off":
        return None
    if not root:
        base = os.environ.get("XDG_CACHE_HOME") or pathlib.Path.home() / ".cache"
        root = pathlib.Path(base) / "ehlib" / "numba"
    suffix = "" if rounding() == "exact" else f"-{rounding()}"
    return pathlib.Path(root) / (source_fingerprint() + suffix)


def jit(func):
    """Compile ``func`` in nopython mode when numba is available, cached in
    :func:`cache_folder`; return it unchanged otherwise."""
    if numba is None:
        return func
    folder = cache_folder()
    if folder is None:
        return numba.njit(cache=False)(func)
    # numba picks a function's cache folder when the function is decorated, from its global
    # setting: set it for ehlib's functions alone, and give it back
    before = numba.config.CACHE_DIR
    numba.config.CACHE_DIR = str(folder)
    try:
        return numba.njit(cache=True)(func)
    finally:
        numba.config.CACHE_DIR = before
