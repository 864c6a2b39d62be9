"""Control performance evaluation: how well an input tracks on the rig, and whether it is better.

The third step of the paper's successive iteration (Section 1: identification, control design,
*control performance evaluation*). An :class:`Evaluation` holds the full-reference error
``r - x_am`` of several consecutive periods measured on the rig. Its figures are those of Table 1
(:func:`ehlib.core.repetitive.tracking_metrics`): the mean over the periods of each period's maximum and
RMS error, the repeatable part (RMS of the period-averaged error) and the non-repeatable part
(RMS of each period's deviation from that average).

Near the noise floor two measurements of the same input differ, so a new input is accepted only
when it beats the current one by more than that noise (:func:`accept`). The noise of a figure is
estimated from the measurement itself by batch means (:func:`batch_standard_error`): the
per-period values are averaged in batches of ``batch`` consecutive periods (the rig's slow supply
variation makes neighbouring periods alike), and the standard error is the spread of the batch
means over the root of their number.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .repetitive import tracking_metrics


#: Periods per batch of the batch means. The per-revolution RMS error of the rig is correlated over
#: several revolutions (the supply drifts slowly: autocorrelation 0.69, 0.46, 0.33, 0.23 at lags
#: 1-4, an integrated time of about 5.5 revolutions), so batches must be longer than that for their
#: means to be nearly independent; with 5 the standard error came out about 25% low.
BATCH = 10


def batch_standard_error(values, batch=BATCH):
    """Standard error of the mean of a series over its first axis, by batch means.

    ``values`` (n, ...) are consecutive measurements (periods); they are averaged in batches of
    ``batch`` consecutive ones, and the standard error is the spread of the batch means over the
    root of their number (elementwise over the trailing axes). NaN with fewer than two batches.
    """
    if int(batch) != batch or batch < 1:
        raise ValueError(f"batch: must be a positive integer, got {batch}")
    values = np.asarray(values, dtype=float)
    n = values.shape[0] // int(batch)
    if n < 2:
        return np.full(values.shape[1:], np.nan) if values.ndim > 1 else float("nan")
    means = values[:n * int(batch)].reshape((n, int(batch)) + values.shape[1:]).mean(axis=1)
    se = np.std(means, axis=0, ddof=1) / np.sqrt(n)
    return se if values.ndim > 1 else float(se)


def nan_metrics():
    """The figures of :func:`ehlib.core.repetitive.tracking_metrics`, each NaN: a run that did not
    happen (a design that failed on the rig)."""
    return {k: float("nan") for k in ("max", "rms", "max_mean", "rms_mean", "nonrepeatable_rms")}


@dataclass
class Evaluation:
    """Periods of full-reference error measured on the rig with one input.

    ``error`` (n_cycles, N) is :math:`r - x_{am}` in m, ``input`` (N,) the input in_xam applied (or,
    for a loop that keeps learning, its mean over the periods), ``output`` (N,) the mean measured
    x_am.

    Parameters
    ----------
    error : array_like, shape (n_cycles, N)
        The error of each period, m (a single period (N,) is taken as one row).
    input : numpy.ndarray, shape (N,)
        The input applied, stored as given.
    output : numpy.ndarray, shape (N,)
        The mean measured output, stored as given.

    Attributes
    ----------
    n_cycles : int
        Number of periods measured.
    metrics : dict of str to float
        :func:`ehlib.core.repetitive.tracking_metrics` over all the periods, m.
    repeatable_error : numpy.ndarray, shape (N,)
        The period-averaged error.

    Examples
    --------
    Synthetic measurements: a repeatable error of 20 micrometres amplitude and 1 micrometre of
    noise, eight periods of 50 samples.

    >>> import numpy as np
    >>> from ehlib.core import evaluation
    >>> rng = np.random.default_rng(0)
    >>> shape = 20e-6 * np.sin(2 * np.pi * np.arange(50) / 50)
    >>> ev = evaluation.Evaluation(error=shape + 1e-6 * rng.standard_normal((8, 50)),
    ...                            input=np.zeros(50), output=np.zeros(50))
    >>> ev.n_cycles, ev.per_cycle("rms").shape, ev.repeatable_error.shape
    (8, (8,), (50,))
    >>> round(1e6 * ev.metrics["rms"], 3), round(1e6 * ev.metrics["nonrepeatable_rms"], 3)
    (14.208, 0.934)
    >>> round(1e6 * ev.standard_error("rms", batch=2), 3)    # micrometres
    0.075
    """

    error: np.ndarray
    input: np.ndarray
    output: np.ndarray

    def __post_init__(self):
        self.error = np.atleast_2d(np.asarray(self.error, dtype=float))

    @property
    def n_cycles(self):
        return self.error.shape[0]

    @property
    def metrics(self):
        """``tracking_metrics`` over all the periods (max, rms, max_mean, rms_mean, ...), m."""
        return tracking_metrics(self.error, self.n_cycles)

    def per_cycle(self, key="rms"):
        """Each period's RMS (``"rms"``) or maximum absolute (``"max"``) error, m."""
        if key == "rms":
            return np.sqrt(np.mean(np.square(self.error), axis=1))
        if key == "max":
            return np.max(np.abs(self.error), axis=1)
        raise ValueError(f"key: expected 'rms' or 'max', got {key!r}")

    def standard_error(self, key="rms", batch=BATCH):
        """Standard error of the mean per-period figure, by batch means (module docstring).

        Returns NaN with fewer than two batches."""
        return batch_standard_error(self.per_cycle(key), batch)

    @property
    def repeatable_error(self):
        """The period-averaged error (N,): the part a learning input can remove."""
        return self.error.mean(axis=0)


def evaluate_input(rig, in_xam, reference, cycles=10, settle=3, online=None):
    """Apply the fixed input ``in_xam`` (N,) from the rig's present state and measure it.

    The first ``settle`` periods (the transient of the change of input) are discarded; the
    next ``cycles`` are returned as an :class:`Evaluation` of the error ``reference - x_am``.
    With ``online`` (an :class:`ehlib.core.learning.OnlineLearning`) the input of each period is
    ``in_xam`` plus the correction learnt from the periods before, starting from none: the
    fixed input operated with its online loop.

    Parameters
    ----------
    rig : object
        Anything with ``advance(in_xam_samples) -> x_am_samples`` (an :class:`ehlib.rig.simulator.Rig`);
        it runs ``(settle + cycles) * N`` samples in one call.
    in_xam : array_like, shape (N,)
        The input of one period, repeated.
    reference : array_like, shape (N,)
        The reference r of one period, m.
    cycles : int, optional
        Periods measured, >= 1 (default 10).
    settle : int, optional
        Periods discarded first, >= 0 (default 3).
    online : OnlineLearning, optional
        The loop that learns from the last period while the rig runs (default none: the input
        is held fixed).

    Returns
    -------
    Evaluation
        ``error`` (cycles, N), ``input`` a copy of ``in_xam`` (the fixed part), ``output`` the
        mean x_am (N,).

    Raises
    ------
    ValueError
        ``in_xam`` and ``reference`` not 1-D of one length, ``cycles`` < 1 or ``settle`` < 0 or
        either not an integer.

    Examples
    --------
    A stand-in for the rig whose output equals its input, so that the run takes no time:

    >>> import numpy as np
    >>> from ehlib.core import evaluation
    >>> class Mirror:
    ...     samples = 0
    ...     def advance(self, in_xam):
    ...         self.samples += in_xam.size
    ...         return in_xam.copy()
    >>> rig = Mirror()
    >>> reference = 1e-3 * np.sin(2 * np.pi * np.arange(50) / 50)
    >>> ev = evaluation.evaluate_input(rig, reference + 1e-6, reference, cycles=4, settle=2)
    >>> ev.error.shape, rig.samples
    ((4, 50), 300)
    >>> round(1e6 * ev.metrics["rms"], 6), round(1e6 * ev.metrics["max"], 6)   # micrometres
    (1.0, 1.0)
    """
    in_xam = np.asarray(in_xam, dtype=float)
    reference = np.asarray(reference, dtype=float)
    if in_xam.ndim != 1 or in_xam.shape != reference.shape:
        raise ValueError("in_xam, reference: expected two 1-D arrays of the period's length")
    for name, val in (("cycles", cycles), ("settle", settle)):
        if int(val) != val or val < (1 if name == "cycles" else 0):
            raise ValueError(f"{name}: must be an integer >= {1 if name == 'cycles' else 0}, "
                             f"got {val}")
    N = in_xam.size
    total = int(settle) + int(cycles)
    if online is None:
        y = rig.advance(np.tile(in_xam, total)).reshape(total, N)[int(settle):]
    else:
        if online.N != N:
            raise ValueError(f"online: its gain is for {online.N} points a period, not {N}")
        v, periods = np.zeros(N), []
        for _ in range(total):
            x = rig.advance(in_xam + v)
            periods.append(x)
            v = online.update(v, reference - x)
        y = np.array(periods)[int(settle):]
    return Evaluation(error=reference[None, :] - y, input=in_xam.copy(), output=y.mean(axis=0))


@dataclass
class Decision:
    """The outcome of :func:`accept`, with the figures it was based on (m).

    ``slack`` is how far the outcome is from the other one, in standard errors of the
    difference: the smallest change of one figure (RMS or maximum) that would change
    ``accepted`` (``nearest`` is the reason it would then have). Below :data:`EDGE` the decision is :attr:`near_threshold`: which
    side it falls is a matter of the noise (and of rounding: another CPU's BLAS may put it on the
    other side), so it is reported as within the noise, not as a finding.
    """

    accepted: bool
    margin: float          # the RMS improvement required: k standard errors of the difference
    rms_change: float      # candidate minus current mean per-period RMS
    max_change: float      # candidate minus current mean per-period maximum
    reason: str
    slack: float = float("inf")    # distance to another outcome, standard errors
    nearest: str = ""              # the reason of that nearest other outcome
    max_margin: float = float("nan")   # the same margin for the maximum figure

    @property
    def near_threshold(self):
        """True when a change of less than :data:`EDGE` standard errors would change it."""
        return bool(self.slack < EDGE)

    @property
    def verdict(self):
        """The decision as the book states it: "accepted", "not accepted", or "within the noise"
        when it is :attr:`near_threshold` (which side it fell is not a finding)."""
        if self.near_threshold:
            return "within the noise"
        return "accepted" if self.accepted else "not accepted"

    @property
    def summary(self):
        """The verdict with its reason ("accepted - RMS error lower beyond the noise"); a verdict
        within the noise alone, its reason being as uncertain as its side."""
        return self.verdict if self.near_threshold else f"{self.verdict} - {self.reason}"


#: A decision closer than this to the other verdict, in standard errors of the difference, is on
#: a knife edge: which side it falls is a matter of the noise of the two measurements. One
#: standard error. (Rounding once acted like noise too: before the controllers were stored as a
#: target holds them, ehlib.core.fixed_point, the slack of the same decision moved by up to 1.9 standard
#: errors between six BLAS kernel sets; now the rig runs the same controller on each, and
#: data/fp_spread.csv shows no difference at all for seeds 0-4.)
EDGE = 1.0


def _verdict(d_rms, d_max, m_rms, m_max):
    """``(accepted, reason)`` of :func:`accept` for the changes and margins (m)."""
    if d_rms < -m_rms and d_max <= m_max:
        return True, "RMS error lower beyond the noise"
    if d_max < -m_max and d_rms <= m_rms:
        return True, "maximum error lower beyond the noise"
    if d_rms > m_rms or d_max > m_max:
        return False, "worse beyond the noise"
    return False, "not better by more than the noise"


def _slack(d_rms, d_max, m_rms, m_max, k):
    """Smallest change of one figure, in standard errors, that changes whether :func:`_verdict`
    accepts, and the reason of the outcome it would change to (``(inf, "")`` when no single
    figure can). The two reasons for accepting (RMS or maximum lower) are one outcome; so are
    the two reasons for not accepting."""
    accepted = _verdict(d_rms, d_max, m_rms, m_max)[0]
    best, nearest = float("inf"), ""
    for axis, value, margin in ((0, d_rms, m_rms), (1, d_max, m_max)):
        se = margin / k if k > 0 and margin > 0 else 0.0
        if se == 0.0:
            continue
        for edge in (-margin, margin):
            for side in (-1.0, 1.0):               # just below and just above the boundary
                point = [d_rms, d_max]
                point[axis] = edge + side * 1e-9 * margin
                other = _verdict(point[0], point[1], m_rms, m_max)
                if other[0] != accepted and abs(value - edge) / se < best:
                    best, nearest = abs(value - edge) / se, other[1]
    return best, nearest


def accept(candidate, current, k=2.0, batch=BATCH):
    """Accept ``candidate`` over ``current`` (two :class:`Evaluation` s) only if it is better.

    Better means: one of the two figures of Table 1 (the mean per-period RMS or maximum error)
    is lower than the current one's by more than ``k`` standard errors of the difference (the
    noise of both measurements, batch means), and the other is not higher by more than its own
    ``k`` standard errors. ``candidate`` None (a design that failed on the rig) is never accepted.
    Returns a :class:`Decision`; its ``margin`` is the RMS one, its ``slack`` the distance to
    another outcome in standard errors (below :data:`EDGE`: within the noise of the threshold).

    Parameters
    ----------
    candidate : Evaluation or None
        The measurement of the new input (None: no result).
    current : Evaluation
        The measurement of the input in force.
    k : float, optional
        Required improvement in standard errors of the difference, finite and >= 0 (default 2).
    batch : int, optional
        Batch length of the batch-means standard error, >= 1 (default :data:`BATCH`). When either
        measurement has fewer than two batches the noise is not estimated and the required
        margin is 0.

    Returns
    -------
    Decision
        ``accepted``, the ``margin`` required, the changes of the RMS and maximum figures
        (candidate minus current, m) and the ``reason``.

    Raises
    ------
    ValueError
        ``k`` negative or not finite, ``batch`` not a positive integer.

    Examples
    --------
    >>> import numpy as np
    >>> from ehlib.core import evaluation
    >>> rng = np.random.default_rng(0)
    >>> shape = 20e-6 * np.sin(2 * np.pi * np.arange(50) / 50)
    >>> def measured(scale):    # forty synthetic periods with 1 micrometre of noise
    ...     return evaluation.Evaluation(error=scale * shape + 1e-6 * rng.standard_normal((40, 50)),
    ...                                  input=np.zeros(50), output=np.zeros(50))
    >>> current = measured(1.0)
    >>> d = evaluation.accept(measured(0.5), current, batch=2)
    >>> d.accepted, d.reason, round(1e6 * d.rms_change, 3), round(1e6 * d.margin, 3)
    (True, 'RMS error lower beyond the noise', -7.046, 0.074)

    The same input measured again is lower by less than the noise, and is not accepted:

    >>> d = evaluation.accept(measured(1.0), current, batch=2)
    >>> d.accepted, d.reason, round(1e6 * d.rms_change, 3), round(1e6 * d.margin, 3)
    (False, 'not better by more than the noise', -0.025, 0.074)
    >>> round(d.slack, 2), d.verdict      # 1.32 standard errors from being accepted
    (1.32, 'not accepted')
    >>> evaluation.accept(None, current).accepted
    False
    """
    if not isinstance(k, (int, float, np.floating)) or not (np.isfinite(k) and k >= 0):
        raise ValueError(f"k: must be a finite number >= 0, got {k!r}")
    if int(batch) != batch or batch < 1:
        raise ValueError(f"batch: must be a positive integer, got {batch}")
    if not isinstance(current, Evaluation):
        raise ValueError(f"current: expected an Evaluation, got {type(current).__name__}")
    if candidate is not None and not isinstance(candidate, Evaluation):
        raise ValueError(f"candidate: expected an Evaluation or None, got "
                         f"{type(candidate).__name__}")
    if candidate is None:
        return Decision(False, float("nan"), float("nan"), float("nan"), "no result on the rig")
    margins = {}
    for key in ("rms", "max"):
        se_a, se_b = candidate.standard_error(key, batch), current.standard_error(key, batch)
        se = np.sqrt(se_a * se_a + se_b * se_b)
        margins[key] = float(k * se) if np.isfinite(se) else 0.0
    new, old = candidate.metrics, current.metrics
    d_rms = new["rms"] - old["rms"]
    d_max = new["max"] - old["max"]
    if not np.isfinite(d_rms) or not np.isfinite(d_max):
        return Decision(False, margins["rms"], d_rms, d_max, "not finite")
    accepted, reason = _verdict(d_rms, d_max, margins["rms"], margins["max"])
    return Decision(accepted, margins["rms"], d_rms, d_max, reason,
                    *_slack(d_rms, d_max, margins["rms"], margins["max"], float(k)),
                    max_margin=margins["max"])
