"""The order and delay of the periodic model of eq. (13) chosen from a log, on data the fit did
not use (``python -m ehlib fit --order auto --delay auto``).

The rule, one for every log:

1. the log's periods are split into :data:`FOLDS` consecutive blocks; for each block, every
   candidate structure (order n of A, degree m of B, delay d) is fitted point by point by the
   least squares of eq. (13) on the samples of the *other* blocks, about the nominal of those
   blocks alone (their periodic mean, :mod:`ehlib.core.nominal`, when the nominal is estimated from
   the log);
2. the fitted model runs free over the held-out block (from the input alone, started from the
   measured samples before it: :func:`ehlib.core.validation.free_run`), and its fit % there is the
   block's score (:func:`ehlib.core.validation.fit_percent`);
3. a candidate's figure is the mean score over the blocks, with its standard error (their spread
   over the square root of their number); the chosen structure is the one with the fewest
   parameters (n + m + 1; between equals, the higher mean) whose mean lies within one standard
   error of the best mean (the one-standard-error rule: no more parameters than the data can
   tell apart).

The free run is scored rather than the one-step prediction because a controller designed on the
model relies on its simulation (the feedforward of eq. 15 is one); the one-step error falls with
every parameter added.
"""
from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np
import pandas as pd

from .checks import integer
from .ident import PeriodicARXModel, PoorExcitationWarning, regressors
from .instrumental import fit_periodic_iv
from .nominal import periodic_mean
from .validation import fit_percent, free_run

#: Consecutive blocks of periods held out in turn.
FOLDS = 5
#: The candidates of ``auto``: orders of A and delays, in samples (with ``nb="search"`` every
#: degree of B from 0 to the candidate's order, :func:`degrees_of_b`).
ORDERS = tuple(range(1, 7))
DELAYS = tuple(range(1, 6))
#: How each candidate is fitted: least squares of eq. (13), or instrumental variables
#: (:mod:`ehlib.core.instrumental`), which sensor noise does not bias.
METHODS = ("ls", "iv")
#: A block's fit below this (an error twice the signal's spread) counts as a free run that
#: diverged: the candidate's figures are -inf.
DIVERGED = -100.0


def rule(folds=FOLDS, estimate_nominal=True, method="ls"):
    """What the rule says (module docstring), as the command line prints it."""
    folds = integer("folds", folds, low=2)
    about = "about the periodic mean of the other blocks" if estimate_nominal else \
        "about the nominal given"
    how = "" if method == "ls" else " by instrumental variables"
    return (f"{folds}-fold cross-validation over consecutive blocks of periods: each candidate "
            f"fitted{how} without a block ({about}) and run free over it; chosen: the fewest "
            f"parameters (between equals the higher fit) whose mean free-run fit is within one "
            f"standard error of the best")


@dataclass
class StructureChoice:
    """The candidates' cross-validated fits and the structure chosen by the rule.

    ``table`` has one row a candidate: ``order``, ``nb``, ``delay``, ``parameters`` (a point's,
    n + m + 1), ``fit_pct`` (the mean free-run fit over the held-out blocks, %), ``fit_se``
    (its standard error), ``worst_pct`` (the lowest block's) and ``chosen``; a candidate with
    too few periods for its parameters has NaN fits, one whose free run diverged on a block
    (a fit below :data:`DIVERGED`) -inf. ``rule`` says the rule (:func:`rule`).
    """

    table: pd.DataFrame
    order: int
    nb: int
    delay: int
    rule: str


#: ``nb`` of :func:`choose_by_prediction` that searches the degree of B too.
SEARCH = "auto"


def degrees_of_b(order, nb=None):
    """The degrees m of B tried with a candidate of order ``order``: ``[order]`` for ``nb`` None
    (m = n), ``[nb]`` for a number, and every degree ``0 .. order`` for :data:`SEARCH` (the
    paper leaves m open, and the book's chapter 7 finds that it decides the design: it is
    measured over its range, not taken as n).

    Parameters
    ----------
    order : int
        The candidate's order n of A, >= 0.
    nb : None, int or "auto", optional
        What ``choose_by_prediction`` was given (default None).

    Returns
    -------
    list of int
        The degrees to try, in increasing order.

    Raises
    ------
    ValueError
        An order below 0, or an ``nb`` that is none of the three.

    Examples
    --------
    >>> from ehlib.core.structure_by_prediction import degrees_of_b
    >>> degrees_of_b(3), degrees_of_b(3, 1), degrees_of_b(3, "auto")
    ([3], [1], [0, 1, 2, 3])
    """
    order = integer("order", order, low=0)
    if nb is None:
        return [order]
    if isinstance(nb, str):
        if nb != SEARCH:
            raise ValueError(f"nb: expected an integer >= 0, None or {SEARCH!r}, got {nb!r}")
        return list(range(order + 1))
    return [integer("nb", nb, low=0)]


def _blocks(periods, folds):
    edges = np.linspace(0, periods, folds + 1).round().astype(int)
    return [(int(a), int(b)) for a, b in zip(edges[:-1], edges[1:]) if b > a]


def fit_without(u, y, period, na, nb, delay, held, window=0, method="ls"):
    """Eq. (13) fitted on every sample of ``(u, y)`` except those ``held`` out (a boolean mask):
    each point's least squares over its equations outside the mask (the regressors may reach
    into it: they are measured samples); ``window`` pools the points j - w .. j + w as
    :func:`ehlib.core.ident.fit_periodic_arx` does.

    Parameters
    ----------
    u, y : numpy.ndarray, shape (n,)
        The log (deviations), whole periods.
    period, na, nb, delay : int
        N and the structure.
    held : numpy.ndarray of bool, shape (n,)
        The samples left out of the fit.
    window : int, optional
        Half-width of the pooled points (default 0: eq. 13).
    method : {"ls", "iv"}, optional
        Least squares (default) or instrumental variables
        (:func:`ehlib.core.instrumental.fit_periodic_iv`, its instruments made over the whole
        input).

    Returns
    -------
    PeriodicARXModel or None
        The model; None when a point has fewer equations than parameters.

    Raises
    ------
    ValueError
        ``held`` not a boolean mask of the log's length.

    Examples
    --------
    >>> import numpy as np
    >>> from ehlib.core import ident, structure_by_prediction
    >>> true = ident.random_periodic_arx(period=8, na=2, nb=1, delay=1, seed=0)
    >>> u = np.random.default_rng(1).standard_normal(8 * 12)
    >>> m = structure_by_prediction.fit_without(u, true.simulate(u), 8, 2, 1, 1, np.zeros(96, bool))
    >>> bool(np.allclose(m.A, true.A) and np.allclose(m.B, true.B))
    True
    """
    held = np.asarray(held)
    if held.dtype != bool or held.shape != y.shape:
        raise ValueError(f"held: expected a boolean mask of {y.size} samples")
    if method not in METHODS:
        raise ValueError(f"method: expected one of {', '.join(METHODS)}, got {method!r}")
    cycles, n_par = y.size // period, na + nb + 1
    if method == "iv":
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", PoorExcitationWarning)
                return fit_periodic_iv(u, y, period, na, nb, delay, window=window, held=held)
        except ValueError:                          # too few equations for a point
            return None
    phi, lag = regressors(u, y, na, nb, delay)
    use = (np.arange(y.size) >= lag) & ~held
    phi = np.where(use[:, None], phi, 0.0).reshape(cycles, period, n_par).transpose(1, 0, 2)
    target = np.where(use, y, 0.0).reshape(cycles, period).T
    counts = use.reshape(cycles, period).sum(axis=0)
    if window:
        shifts = range(-window, window + 1)
        phi = np.concatenate([np.roll(phi, -s, axis=0) for s in shifts], axis=1)
        target = np.concatenate([np.roll(target, -s, axis=0) for s in shifts], axis=1)
        counts = sum(np.roll(counts, -s) for s in shifts)
    if counts.min() < n_par:
        return None
    q, r = np.linalg.qr(phi)                              # every point in one stacked QR
    z = np.einsum("jcp,jc->jp", q, target)
    try:
        theta = np.linalg.solve(r, z[..., None])[..., 0]
    except np.linalg.LinAlgError:                        # a point with singular regressors
        theta = np.array([np.linalg.lstsq(p, t, rcond=None)[0] for p, t in zip(phi, target)])
    A = np.concatenate([np.ones((period, 1)), theta[:, :na]], axis=1)
    return PeriodicARXModel(A=A, B=theta[:, na:].copy(), delay=delay, window=window)


def choose_by_prediction(u, y, period, orders=ORDERS, delays=DELAYS, nb=None, window=0,
                         folds=FOLDS, estimate_nominal=True, method="ls"):
    """The structure of eq. (13) for the log ``(u, y)`` by the rule of the module docstring.

    Parameters
    ----------
    u, y : array_like, shape (n,)
        The log: raw (``estimate_nominal``: each fit about its own training blocks' periodic
        mean) or deviations about a nominal already subtracted.
    period : int
        The period N, in samples.
    orders, delays : sequence of int
        The candidate orders of A (>= 0) and delays (>= 0).
    nb : int or "auto", optional
        The degree m of B of every candidate (default: each candidate's order);
        :data:`SEARCH`: every degree from 0 to the candidate's order (:func:`degrees_of_b`).
    window : int, optional
        The window of eq. (13) of every candidate (default 0).
    folds : int, optional
        Blocks of periods (default :data:`FOLDS`), 2 .. the log's periods.
    estimate_nominal : bool, optional
        Subtract each fit's own periodic mean (default True).
    method : {"ls", "iv"}, optional
        How each candidate is fitted (:data:`METHODS`; default least squares).

    Returns
    -------
    StructureChoice
        The table of candidates and the structure chosen.

    Raises
    ------
    ValueError
        A log that is not whole periods or has fewer periods than ``folds``, an argument out of
        range, or no candidate with enough periods for its parameters.

    Examples
    --------
    >>> import numpy as np
    >>> from ehlib.core import ident, structure_by_prediction
    >>> true = ident.random_periodic_arx(period=10, na=2, nb=2, delay=2, seed=1)
    >>> rng = np.random.default_rng(0)
    >>> u = rng.standard_normal(10 * 40)
    >>> y = true.simulate(u, noise=1e-3 * rng.standard_normal(u.size))
    >>> c = structure_by_prediction.choose_by_prediction(u, y, 10, orders=(1, 2, 3),
    ...                                              delays=(1, 2, 3), estimate_nominal=False)
    >>> c.order, c.nb, c.delay
    (2, 2, 2)
    """
    period = integer("period", period, low=1)
    u, y = np.asarray(u, dtype=float), np.asarray(y, dtype=float)
    if u.ndim != 1 or u.shape != y.shape or u.size % period:
        raise ValueError(f"u, y: expected a log of whole periods of {period}")
    periods = u.size // period
    folds = integer("folds", folds, low=2, high=max(periods, 2))
    if periods < folds:
        raise ValueError(f"u, y: {periods} periods are fewer than the {folds} blocks")
    orders = [integer("orders", o, low=0) for o in orders]
    delays = [integer("delays", d, low=0) for d in delays]
    if not orders or not delays:
        raise ValueError("orders, delays: expected at least one candidate each")
    window = integer("window", window, low=0)
    degrees_of_b(0, nb)                                   # nb checked before any fit
    if method not in METHODS:
        raise ValueError(f"method: expected one of {', '.join(METHODS)}, got {method!r}")
    which = np.arange(u.size) // period
    rows = []
    for order, m in [(o, m) for o in orders for m in degrees_of_b(o, nb)]:
        for delay in delays:
            scores = []
            for a, b in _blocks(periods, folds):
                held = (which >= a) & (which < b)
                du, dy = u, y
                if estimate_nominal:
                    keep = ~held.reshape(periods, period)[:, 0]
                    nominal = periodic_mean(u.reshape(periods, period)[keep].ravel(),
                                            y.reshape(periods, period)[keep].ravel(), period)
                    du, dy = nominal.deviations(u, y)
                model = fit_without(du, dy, period, order, m, delay, held, window, method)
                if model is None:
                    scores = []
                    break
                start = max(a * period, max(order, delay + m))
                run = free_run(model, du, dy, start)
                scores.append(fit_percent(dy[start:b * period], run[start:b * period]))
            scores = np.array(scores)
            if scores.size and np.min(scores) < DIVERGED:
                scores = np.full(scores.size, -np.inf)      # a free run that runs away
            finite = scores.size and np.all(np.isfinite(scores))
            rows.append({"order": order, "nb": m, "delay": delay, "parameters": order + m + 1,
                         "fit_pct": float(scores.mean()) if scores.size else np.nan,
                         "fit_se": float(scores.std(ddof=1) / np.sqrt(scores.size))
                         if finite else np.nan,
                         "worst_pct": float(scores.min()) if scores.size else np.nan})
    table = pd.DataFrame(rows)
    usable = table[np.isfinite(table["fit_pct"])]
    if usable.empty and (table["fit_pct"] == -np.inf).any():
        pool = (f"the window of {window} points given pools neighbouring points already: a "
                f"wider one pools more" if window else
                "pool neighbouring points with a window (--window)")
        raise ValueError(f"u, y: every candidate's free run diverged on a held-out block (a log "
                         f"too noisy for a model of each point, by {method}: {pool}, or log "
                         f"more periods)")
    if usable.empty:
        raise ValueError(f"u, y: {periods} periods are too few for every candidate's parameters "
                         f"once a block is held out; log more periods")
    best = usable.loc[usable["fit_pct"].idxmax()]
    bar = best["fit_pct"] - (best["fit_se"] if np.isfinite(best["fit_se"]) else 0.0)
    eligible = usable[usable["fit_pct"] >= bar]
    chosen = eligible.assign(minus=-eligible["fit_pct"]).sort_values(
        ["parameters", "minus"], kind="stable").index[0]
    table["chosen"] = table.index == chosen
    row = table.loc[chosen]
    return StructureChoice(table=table, order=int(row["order"]), nb=int(row["nb"]),
                           delay=int(row["delay"]), rule=rule(folds, estimate_nominal, method))
