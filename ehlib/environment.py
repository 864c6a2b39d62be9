"""The computational environment a result was computed in: packages, CPU, BLAS and its kernels.

Rounding differs from one CPU to the next (OpenBLAS picks its kernels for the CPU), so a
reproduction states where it was executed. :func:`describe` returns it as plain data.
"""
from __future__ import annotations

import ctypes
import glob
import os
import pathlib
import platform
from importlib import metadata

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


def openblas_kernels():
    """``library -> (configuration, core type)`` of the OpenBLAS builds numpy and scipy load.

    Read from the libraries themselves (``*_get_config64_`` and ``*_get_corename64_``); empty
    where they are not OpenBLAS wheels.
    """
    import numpy
    import scipy

    out = {}
    for package in (numpy, scipy):
        folder = pathlib.Path(package.__path__[0]).parent / f"{package.__name__}.libs"
        for lib in sorted(glob.glob(str(folder / "*openblas*"))):
            handle = ctypes.CDLL(lib)
            values = []
            for what in ("get_config", "get_corename"):
                names = [p + what + s for p in ("scipy_openblas_", "openblas_") for s in ("64_", "")]
                func = next((getattr(handle, n) for n in names if hasattr(handle, n)), None)
                if func is None:
                    values.append("unknown")
                    continue
                func.restype = ctypes.c_char_p
                values.append(func().decode())
            out[package.__name__] = tuple(values)
    return out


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
