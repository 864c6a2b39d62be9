"""Optional compilation: ``jit(f)`` is ``numba.njit(f)`` when numba is installed, else ``f``.

numba is there only for speed (the rig loop runs per sample at 20 kHz integration); the very same
source runs as plain Python without it, or with ``NUMBA_DISABLE_JIT=1``, which a test uses.
"""
try:
    import numba
except ImportError:  # pragma: no cover - exercised where numba is absent
    numba = None


def jit(func):
    """Compile ``func`` in nopython mode when numba is available; return it unchanged otherwise."""
    if numba is None:
        return func
    return numba.njit(cache=False)(func)

# No on-disk cache: numba's cache of a function does not notice edits to the functions it calls
# in other files (the rig loop would keep running old physics), and compiling takes about 2 s.
