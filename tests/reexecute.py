"""Re-execute the book's notebooks, several at a time, under chosen floating-point configurations.

A *configuration* is a set of environment variables for the kernel that decide how the
floating-point results round: ``OPENBLAS_CORETYPE`` picks OpenBLAS's kernels (by default it picks
them for the CPU, which is why a result can differ from one machine to the next in its last
digits), the number of BLAS threads, and ``EHLIB_ROUNDING=perturbed``, which moves every result
of ehlib's elementary functions by one ulp on a fixed pattern (:mod:`ehlib._libm`: another C
library or another CPU). :func:`configurations` gives the one a developer's machine uses and a
second one, so that ``make test`` sees what another machine would see without one.

Each notebook runs in its own kernel (nbclient), one notebook per worker process; the executed
copies are written to ``_build/reexecuted/<configuration>/`` for inspection.
"""
from __future__ import annotations

import concurrent.futures
import os
import pathlib
import platform
import time

ROOT = pathlib.Path(__file__).resolve().parents[1]
NOTEBOOKS = sorted((ROOT / "notebooks").glob("*.ipynb")) + sorted((ROOT / "book").glob("*.ipynb"))
OUT = ROOT / "_build" / "reexecuted"
#: One BLAS thread per kernel: the notebooks run side by side, one per core.
THREADS = {"OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}
#: The name of the second configuration starts so: the rounding perturbation.
PERTURBED = "perturbed"


def is_perturbed(config):
    """Whether the configuration named ``config`` is the rounding perturbation."""
    return config.startswith(PERTURBED)


def configurations(environ=None):
    """``name -> environment`` of the two floating-point configurations ``make test`` checks.

    The first is the machine's own (``OPENBLAS_CORETYPE`` as set, or OpenBLAS's choice for the
    CPU; ``EHLIB_ROUNDING`` exact). The second is the rounding perturbation
    (``EHLIB_ROUNDING=perturbed``) with other BLAS kernels forced: ``Prescott`` (SSE3, which
    every x86-64 CPU runs), or ``Nehalem`` when the first already is Prescott. OpenBLAS has no
    such switch on other architectures; there the second configuration changes the number of
    BLAS threads instead (two, against one), which changes how some LAPACK routines block their
    sums. Under the second a seed's numbers are another draw of the rig's noise
    (:mod:`tests.claims`: the book's findings must not move, its draws stay within their spread).
    ``EHLIB_FP_CONFIGS=own`` checks the first only.
    """
    environ = os.environ if environ is None else environ
    own = environ.get("OPENBLAS_CORETYPE", "")
    first = dict(THREADS, EHLIB_ROUNDING="exact")
    if own:
        first["OPENBLAS_CORETYPE"] = own
    configs = {f"own-{own or 'cpu'}": first}
    if environ.get("EHLIB_FP_CONFIGS", "both") == "own":
        return configs
    perturbed = dict(THREADS, EHLIB_ROUNDING="perturbed")
    if platform.machine().lower() in ("x86_64", "amd64"):
        other = "Nehalem" if own.lower() == "prescott" else "Prescott"
        configs[f"{PERTURBED}-{other}"] = dict(perturbed, OPENBLAS_CORETYPE=other)
    else:
        configs[f"{PERTURBED}-threads-2"] = dict(perturbed, OPENBLAS_NUM_THREADS="2",
                                                 OMP_NUM_THREADS="2")
    return configs


def execute(path, env, out_dir, timeout=900, prelude=None):
    """Execute the notebook at ``path`` with ``env`` added to the kernel's environment.

    ``prelude``: code run first, in a cell of its own (a test changes a setting with it; the
    cell is removed again before the notebook is returned). Returns ``(executed notebook as a
    dict, seconds, error text or None)``; the executed copy is written to ``out_dir``.
    """
    import nbformat
    from nbclient import NotebookClient
    from nbclient.exceptions import CellExecutionError

    os.environ.update(env)
    if "OPENBLAS_CORETYPE" not in env:
        os.environ.pop("OPENBLAS_CORETYPE", None)
    nb = nbformat.read(path, as_version=4)
    if prelude:
        nb.cells.insert(0, nbformat.v4.new_code_cell(prelude))
    client = NotebookClient(nb, timeout=timeout, kernel_name="python3",
                            resources={"metadata": {"path": str(path.parent)}})
    start = time.perf_counter()
    error = None
    try:
        client.execute()
    except CellExecutionError as exc:
        error = str(exc)
    seconds = time.perf_counter() - start
    if prelude:
        nb.cells.pop(0)
    out_dir = pathlib.Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    nbformat.write(nb, out_dir / path.name)
    return nbformat.from_dict(nb), seconds, error


#: Seconds each notebook took (measured): the longest start first, so that no core is left
#: alone with a long one at the end. A notebook not listed counts as a short one.
SECONDS = {"09-learning-from-the-measured-error": 40, "07-second-iteration": 35,
           "06-first-iteration": 30, "11-your-own-periodic-system": 30, "07-what-decides": 30,
           "06-modified-method": 15,
           "05-periodic-repetitive-control": 22, "08-conclusions-and-beyond": 15}


def execute_all(configs, notebooks=NOTEBOOKS, workers=None, out=OUT, extra=()):
    """Execute every notebook under every configuration, ``workers`` at a time (default: the
    number of cores). Returns ``{(config, stem): (notebook, seconds, error)}``.

    ``extra``: more runs, ``(label, env, path, prelude)``, returned under ``(label, stem)``.
    """
    workers = workers or os.cpu_count() or 1
    jobs = [(name, env, path, None) for path in notebooks for name, env in configs.items()]
    jobs = sorted(jobs + list(extra), key=lambda j: -SECONDS.get(j[2].stem, 15))
    results = {}
    with concurrent.futures.ProcessPoolExecutor(max_workers=workers) as pool:
        futures = {pool.submit(execute, path, env, out / label, prelude=prelude):
                   (label, path.stem) for label, env, path, prelude in jobs}
        for future in concurrent.futures.as_completed(futures):
            results[futures[future]] = future.result()
    return results
