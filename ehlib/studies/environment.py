"""The computational environment a result was computed in: packages, CPU, BLAS and its kernels.

Rounding differs from one CPU to the next (OpenBLAS picks its kernels for the CPU), so a
reproduction states where it was executed. :func:`describe` returns it as plain data.
"""
from __future__ import annotations

import contextlib
import ctypes
import glob
import os
import pathlib
import platform
from importlib import metadata

import numpy
import scipy

#: The packages whose versions decide the book's numbers and pages.
PACKAGES = ("numpy", "scipy", "control", "slycot", "numba", "pandas", "matplotlib", "myst-nb",
            "jupyter-book", "nbclient")


def _cpu_model():
    try:
        for line in pathlib.Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def _openblas_libraries():
    """``(package, handle)`` of each OpenBLAS library numpy and scipy ship (their ``*.libs``)."""
    for package in (numpy, scipy):
        folder = pathlib.Path(package.__path__[0]).parent / f"{package.__name__}.libs"
        for lib in sorted(glob.glob(str(folder / "*openblas*"))):
            yield package.__name__, ctypes.CDLL(lib)


def _openblas_function(handle, what, restype, argtypes=()):
    """OpenBLAS's ``what`` (e.g. ``"get_corename"``) under whichever of its exported names the
    build uses, typed; None if the library has none of them."""
    names = [p + what + s for p in ("scipy_openblas_", "openblas_") for s in ("64_", "")]
    func = next((getattr(handle, n) for n in names if hasattr(handle, n)), None)
    if func is not None:
        func.restype, func.argtypes = restype, list(argtypes)
    return func


def openblas_kernels():
    """``library -> (configuration, core type)`` of the OpenBLAS builds numpy and scipy load.

    Read from the libraries themselves (``*_get_config64_`` and ``*_get_corename64_``); empty
    where they are not OpenBLAS wheels.
    """
    out = {}
    for name, handle in _openblas_libraries():
        funcs = [_openblas_function(handle, what, ctypes.c_char_p) for what in ("get_config",
                                                                                "get_corename")]
        out[name] = tuple("unknown" if f is None else f().decode() for f in funcs)
    return out


def openblas_threads():
    """``library -> threads`` each OpenBLAS build numpy and scipy load runs with, asked of the
    library itself (``*_get_num_threads64_``: ``OPENBLAS_NUM_THREADS`` when the library loaded,
    else the cores, unless :func:`one_blas_thread` holds it at one); empty where they are not
    OpenBLAS wheels."""
    out = {}
    for name, handle in _openblas_libraries():
        func = _openblas_function(handle, "get_num_threads", ctypes.c_int)
        if func is not None:
            out[name] = int(func())
    return out


def _set_openblas_threads(threads):
    for name, handle in _openblas_libraries():
        func = _openblas_function(handle, "set_num_threads", None, [ctypes.c_int])
        if func is not None and name in threads:
            func(int(threads[name]))


@contextlib.contextmanager
def one_blas_thread():
    """Inside the ``with`` block every OpenBLAS library numpy and scipy load runs one thread,
    as the study engine's workers do (:mod:`ehlib.studies.engine`); after it, as many as before.

    With more threads, some kernel sets (``OPENBLAS_CORETYPE=Prescott``) split sums otherwise
    and change the last bits of a result (a spectral radius, say).
    """
    before = openblas_threads()
    _set_openblas_threads({name: 1 for name in before})
    try:
        yield
    finally:
        _set_openblas_threads(before)


def describe():
    """The environment as a dict of strings: Python, the :data:`PACKAGES`, the machine, the CPU,
    OpenBLAS's configuration and the core type it runs, and the variables that choose them."""
    out = {"python": platform.python_version(), "machine": platform.machine(),
           "cpu": _cpu_model(), "cores": str(os.cpu_count())}
    for name in PACKAGES:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = "not installed"
    for lib, (config, core) in openblas_kernels().items():
        out[f"{lib}: BLAS"] = config
        out[f"{lib}: BLAS core type"] = core
    for var in ("OPENBLAS_CORETYPE", "OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS"):
        out[var] = os.environ.get(var, "(not set)")
    return out
