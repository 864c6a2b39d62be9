"""The engine the studies run on: dask.distributed, on this machine's cores or on a cluster.

A study is a list of jobs, each a plain tuple that carries its own seed, and a module-level
function that turns one job into rows (a ``pandas.DataFrame``). The engine runs the jobs where
Dask puts them and hands back, for each, a *record*: plain data (lists of numbers and strings)
holding the rows exactly, or the error the job raised. The client never holds a result object,
only records, and lets go of each one's future as soon as it is handed on.

* :func:`connect` -- a Dask client: a ``LocalCluster`` of worker processes, one thread each, on
  this machine's cores (default), or a running scheduler (``tcp://HOST:PORT``);
* :func:`run_job` -- what a worker runs: one job, timed, as a record;
* :func:`outcomes` -- submits jobs to a client and yields ``(index, record)`` as each finishes;
* :func:`map_rows` -- every job's rows in job order, in this process or on a client;
* :func:`to_record`, :func:`from_record` -- rows to plain data and back, bit for bit;
* :func:`code_fingerprint` -- what decides the numbers (ehlib's source, its input files, the
  numerical packages' versions); a record from a worker with another fingerprint is refused.

Every worker runs one BLAS thread (the nanny starts it with ``OPENBLAS_NUM_THREADS=1``, as Dask
does by default; :func:`run_job` asks OpenBLAS itself and refuses to run otherwise), so that a
job computes the same numbers on any worker.
"""
from __future__ import annotations

import contextlib
import functools
import hashlib
import json
import os
import platform
import socket
import time
import traceback
import uuid
from importlib import metadata

import numpy as np
import pandas as pd

from .._jit import rounding, source_fingerprint
from ..files.csv_tables import DATA_DIR
from .environment import one_blas_thread, openblas_threads

#: The variables that give a worker process one BLAS thread; set before it starts (numpy reads
#: them when it loads).
ONE_THREAD = {"OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}
#: The packages whose versions decide the numbers (with ehlib's own source and inputs).
NUMERIC_PACKAGES = ("numpy", "scipy", "control", "slycot", "numba", "pandas")
#: How long to wait for a scheduler given by address.
CONNECT_TIMEOUT = "20s"


def cores():
    """The cores this process may run on (its CPU affinity).

    Returns
    -------
    int
        At least 1: the default number of workers of a local cluster.
    """
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:                       # pragma: no cover - not Linux
        return max(1, os.cpu_count() or 1)


@contextlib.contextmanager
def connect(scheduler=None, workers=None):
    """A Dask client for the duration of the ``with`` block.

    Parameters
    ----------
    scheduler : str, optional
        The address of a running scheduler, ``tcp://HOST:PORT``: its workers run the jobs.
        Without it, a ``LocalCluster`` on this machine, closed at the end of the block.
    workers : int, optional
        The local cluster's worker processes (default :func:`cores`), one thread each, each
        started with :data:`ONE_THREAD`. Not with ``scheduler``.

    Yields
    ------
    dask.distributed.Client

    Raises
    ------
    ValueError
        Naming ``scheduler`` when nothing answers at the address, or ``workers`` when it is
        not a whole number of at least 1 (or is given with ``scheduler``).

    Examples
    --------
    >>> from ehlib.studies.engine import connect, map_rows
    >>> with connect(workers=2) as client:                          # doctest: +SKIP
    ...     tables = map_rows(job_function, jobs, client)
    """
    import dask
    from dask.distributed import Client, LocalCluster

    if scheduler:
        if workers is not None:
            raise ValueError("workers: a count of local workers; with a scheduler, the "
                             "cluster's own workers run the jobs")
        _require_reachable(scheduler)
        try:
            client = Client(scheduler, timeout=CONNECT_TIMEOUT)
        except Exception as exc:          # OSError, TimeoutError, ValueError for a bad address
            raise ValueError(f"scheduler: cannot reach {scheduler} ({exc})") from None
        with client:
            yield client
        return
    workers = cores() if workers is None else workers
    if isinstance(workers, bool) or int(workers) != workers or workers < 1:
        raise ValueError(f"workers: must be a whole number of at least 1, got {workers!r}")
    environ = {f"distributed.nanny.pre-spawn-environ.{k}": v for k, v in ONE_THREAD.items()}
    with dask.config.set(environ), \
            LocalCluster(n_workers=int(workers), threads_per_worker=1, processes=True,
                         dashboard_address=":0") as cluster, Client(cluster) as client:
        yield client


def _require_reachable(address):
    """A ``ValueError`` naming ``scheduler`` unless something listens at a ``tcp://HOST:PORT``
    ``address`` (checked with a plain socket first: a Dask client that fails to connect would
    still try to close itself at exit, and wait); other schemes are left to Dask."""
    from distributed.comm.addressing import parse_address, parse_host_port

    try:
        scheme, location = parse_address(address)
        if scheme not in ("tcp", "tls"):
            return
        host, port = parse_host_port(location)
        socket.create_connection((host, port), timeout=float(CONNECT_TIMEOUT[:-1])).close()
    except (OSError, ValueError, TypeError) as exc:
        raise ValueError(f"scheduler: cannot reach {address} ({exc})") from None


#: The files under ``data/`` that ehlib reads as inputs (``cam.CAM_FILE``,
#: ``inner_controllers.CONTROLLER_FILE``, ``paper.REPORTED_FILE``, ``params.PARAMETER_FILE``,
#: ``params.VARIANT_FILE``; named here so that the fingerprint need not import those modules).
INPUT_FILES = ("cam_profile.csv", "inner_controllers.json", "paper_reported.csv",
               "rig_parameters.csv", "rig_variants.csv")


@functools.cache
def code_fingerprint():
    """A short hash of what decides a job's numbers.

    Hashes ehlib's source files (:func:`ehlib._jit.source_fingerprint`), the input files it reads (:data:`INPUT_FILES`), the versions of
    :data:`NUMERIC_PACKAGES` and Python's, and the rounding of ehlib's elementary functions
    (``EHLIB_ROUNDING``, :func:`ehlib._jit.rounding`): the same on every worker of one
    environment. Rows computed under two fingerprints are never mixed (:func:`outcomes`, the
    study folders), so a perturbed run never resumes an exact one.

    Returns
    -------
    str
        16 hexadecimal digits.
    """
    digest = hashlib.sha256(source_fingerprint().encode())
    for path in [DATA_DIR / name for name in INPUT_FILES]:
        digest.update(path.name.encode() + b"\0" + path.read_bytes() + b"\0")
    for name in NUMERIC_PACKAGES:
        digest.update(f"{name}=={metadata.version(name)}\0".encode())
    digest.update(f"python=={platform.python_version()}".encode())
    if rounding() != "exact":
        digest.update(f"\0rounding=={rounding()}".encode())
    return digest.hexdigest()[:16]


def _plain(value):
    """A numpy scalar as the Python scalar it holds; anything else as it is."""
    return value.item() if isinstance(value, np.generic) else value


def to_record(table):
    """Rows as plain data, which :func:`from_record` turns back into the same table.

    Parameters
    ----------
    table : pandas.DataFrame
        Columns of unique names, of numbers, booleans and strings.

    Returns
    -------
    dict
        ``{"columns": [...], "dtypes": [...], "data": [...]}``, ``data`` one list a column of
        Python numbers, booleans, strings and NaN: through JSON and :func:`from_record`, every
        value comes back bit for bit and every column with its dtype.

    Raises
    ------
    ValueError
        Naming ``table`` when two columns share a name.
    """
    if not table.columns.is_unique:
        raise ValueError(f"table: columns must be unique, got {list(table.columns)}")
    return {"columns": [str(c) for c in table.columns],
            "dtypes": [str(t) for t in table.dtypes],
            "data": [[_plain(v) for v in table.iloc[:, k].tolist()]
                     for k in range(table.shape[1])]}


def from_record(record):
    """The table of a :func:`to_record` record.

    Parameters
    ----------
    record : dict
        As :func:`to_record` returns it (or read back from JSON).

    Returns
    -------
    pandas.DataFrame
        The rows, with a fresh ``RangeIndex``.
    """
    columns = {c: pd.Series(values, dtype=dtype) for c, dtype, values in
               zip(record["columns"], record["dtypes"], record["data"])}
    return pd.DataFrame(columns)


def _stored(table):
    """:func:`to_record` of ``table``, checked to come back unchanged through JSON (as the
    study folders store it); a ``ValueError`` otherwise, so that no row is stored altered."""
    record = to_record(table)
    back = from_record(json.loads(json.dumps(record)))
    try:
        pd.testing.assert_frame_equal(table.reset_index(drop=True), back, check_exact=True)
    except AssertionError as exc:
        raise ValueError(f"rows: would not be stored exactly ({exc})") from None
    return record


def _require_one_blas_thread():
    """A ``RuntimeError`` unless every OpenBLAS library loaded here runs one thread."""
    threads = openblas_threads()
    if any(n != 1 for n in threads.values()):
        raise RuntimeError(f"this worker runs {threads} BLAS threads, not 1: start it with "
                           + " ".join(f"{k}=1" for k in ONE_THREAD)
                           + " (a `dask worker` with its nanny, the default, does)")


def run_job(func, job, one_thread=True):
    """What a worker runs: ``func(job)``, timed, as a record (plain data).

    Parameters
    ----------
    func : callable
        A module-level function: a job -> its rows (a ``pandas.DataFrame``).
    job : object
        The job, carrying its own seed.
    one_thread : bool
        Refuse to run unless every OpenBLAS library loaded here runs one thread (what the
        workers promise: the same numbers on any worker).

    Returns
    -------
    dict
        ``{"status": "done", "rows": to_record(rows), ...}``, or ``{"status": "failed",
        "error": "<type>: <message>", "traceback": ...}`` when the job raised (or its rows
        would not be stored exactly); both with ``started`` (clock time, s since the epoch),
        ``seconds`` (the job's own time), ``worker`` (host:pid) and ``code``
        (:func:`code_fingerprint`).
    """
    start = time.perf_counter()
    record = {"worker": f"{platform.node()}:{os.getpid()}", "code": code_fingerprint(),
              "started": time.time()}
    try:
        if one_thread:
            _require_one_blas_thread()
        record.update(status="done", rows=_stored(func(job)))
    except Exception as exc:
        record.update(status="failed", error=f"{type(exc).__name__}: {exc}",
                      traceback=traceback.format_exc())
    record["seconds"] = time.perf_counter() - start
    return record


def _lost(exc):
    """The record of a job Dask could not finish (its workers died, or it was cancelled)."""
    return {"status": "failed", "error": f"{type(exc).__name__}: {exc}", "traceback": "",
            "seconds": float("nan"), "worker": "", "code": code_fingerprint()}


def outcomes(client, func, jobs):
    """Run ``func(job)`` for every job on the Dask ``client``, yielding each record as it comes.

    Each future is let go once its record is yielded, so that the client holds no more than
    the records not yet handed on. A job whose worker dies is run again by Dask on another one
    (up to ``distributed.scheduler.allowed-failures`` times, then it is yielded as failed).

    Parameters
    ----------
    client : dask.distributed.Client
    func : callable
        A module-level function (a job -> its rows), importable on the workers.
    jobs : iterable
        The jobs, each carrying its own seed.

    Yields
    ------
    index, record : int, dict
        The job's index in ``jobs`` and its :func:`run_job` record, in the order the jobs
        finish. A record computed under another :func:`code_fingerprint` than this process's
        is yielded as failed, saying so.
    """
    from dask.distributed import as_completed

    jobs = list(jobs)
    token = uuid.uuid4().hex[:8]
    futures = client.map(functools.partial(run_job, func), jobs, pure=False,
                         key=[f"{func.__name__}-{token}-{i}" for i in range(len(jobs))])
    index = {f.key: i for i, f in enumerate(futures)}
    pending = as_completed(futures)
    del futures
    for future in pending:
        try:
            record = future.result()
        except Exception as exc:                 # KilledWorker, CancelledError
            record = _lost(exc)
        if record["code"] != code_fingerprint():
            record = dict(_lost(RuntimeError(
                f"worker {record['worker']} runs other code or packages (fingerprint "
                f"{record['code']}, here {code_fingerprint()})")), worker=record["worker"])
        i = index.pop(future.key)
        future.release()
        yield i, record


def map_rows(func, jobs, client=None):
    """``[func(job) for job in jobs]``, in this process or on a Dask client.

    Parameters
    ----------
    func : callable
        A module-level function: a job -> its rows (a ``pandas.DataFrame``).
    jobs : iterable
        The jobs, each carrying its own seed: the rows are the same wherever they run.
    client : dask.distributed.Client, optional
        Where to run them (:func:`connect`); None: here, one after the other, with one BLAS
        thread as on the workers (:func:`ehlib.studies.environment.one_blas_thread`).

    Returns
    -------
    list of pandas.DataFrame
        The rows of each job, in the order of ``jobs``.

    Raises
    ------
    RuntimeError
        On a client, naming the first job that failed and its error.
    """
    jobs = list(jobs)
    if client is None:
        with one_blas_thread():                  # as on the workers
            return [func(job) for job in jobs]
    tables = [None] * len(jobs)
    for i, record in outcomes(client, func, jobs):
        if record["status"] != "done":
            raise RuntimeError(f"job {jobs[i]!r} failed: {record['error']}")
        tables[i] = from_record(record["rows"])
    return tables
