"""The simulated rig: nonlinear physics, analog loop, discrete H-infinity loop, encoder, pump.

:class:`Rig` is the only door the algorithms use. It takes the sampled command ``in_xam`` (m,
2 kHz) and returns what the laser encoder measures, ``x_am`` (m, quantised to 0.6 micron). Its
state, parameters and noise are hidden: identification and control only excite and measure it.

One sample k of the loop (sample time T = 0.5 ms)::

    x_am(k)  = Q_0.6um( x(kT) + n(k) )              encoder reading at the start of the sample
    e(k)     = in_xam(k) - x_am(k)
    v3m(k)   = C_K xi(k) + D_K e(k),  xi(k+1) = A_K xi(k) + B_K e(k)      H-infinity controller
    physics  integrated over [kT, (k+1)T) with v3m(k) held and supply pressure p_s(k),
             by ``substeps`` classical RK4 steps (:mod:`ehlib.rig.hydraulics`)

so ``x_am(k)`` depends on ``in_xam`` up to ``k - 1`` at the latest; with the strictly proper
H-infinity controller the first sample that moves it is ``k - 2`` (delay d = 2 of eq. 3). The supply pressure
varies as ``p_s(k) = p_s0 (1 + drift(k) + ripple(k))``: a first-order (Ornstein-Uhlenbeck) drift and
the pump ripple at a frequency not synchronous with the cam, both drawn from the rig's seed.

The loop is compiled with numba when it is installed (set ``NUMBA_DISABLE_JIT=1`` to run the very
same source as plain Python, as a test does).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import hydraulics
from .. import _libm
from .._jit import jit
from .hydraulics import rk4_step
from .inner_controllers import stored_controller
from .faults import RIG_FAULTS, OutOfRange, RigFault  # noqa: F401 (the rig's faults, named here too)
from .params import resolve_parameters

def _loop(s, xi, in_xam, p_supply, noise, p, a_k, b_k, c_k, d_k, h, n_sub, resolution,
          x_out, record):
    """Run the sampled loop over ``len(in_xam)`` samples, in place on s and xi (see module doc)."""
    k1 = np.zeros(8)
    k2 = np.zeros(8)
    k3 = np.zeros(8)
    k4 = np.zeros(8)
    tmp = np.zeros(8)
    n_xi = xi.shape[0]
    xi_new = np.zeros(n_xi)
    keep = record.shape[0] > 0
    for k in range(in_xam.shape[0]):
        x_meas = s[7] + noise[k]
        if resolution > 0.0:                  # the encoder's steps (0: an exact reading)
            x_meas = resolution * math.floor(x_meas / resolution + 0.5)
        e = in_xam[k] - x_meas
        v3m = d_k * e
        for i in range(n_xi):
            v3m += c_k[i] * xi[i]
        for i in range(n_xi):
            acc = b_k[i] * e
            for j in range(n_xi):
                acc += a_k[i, j] * xi[j]
            xi_new[i] = acc
        for i in range(n_xi):
            xi[i] = xi_new[i]
        if keep:
            for i in range(8):
                record[k, i] = s[i]
            record[k, 8] = v3m
            record[k, 9] = p_supply[k]
        for _ in range(n_sub):
            rk4_step(s, v3m, p_supply[k], p, h, k1, k2, k3, k4, tmp)
        x_out[k] = x_meas


_loop = jit(_loop)


@jit
def _ar1(shocks, phi, last):
    """``d(k) = phi d(k-1) + shocks(k)`` from ``d(-1) = last`` (the first-order filter that
    ``scipy.signal.lfilter([1], [1, -phi], shocks, zi=[phi last])`` is, in its order of
    operations: the same numbers to the last bit)."""
    out = np.empty(shocks.shape[0])
    z = phi * last
    for k in range(shocks.shape[0]):
        d = shocks[k] + z
        out[k] = d
        z = phi * d
    return out


def inner_controller(params):
    """The inner H-infinity controller of a rig with ``params``, as the arrays ``(A_K, B_K,
    C_K, D_K)`` its loop runs: the stored as-built design (:mod:`ehlib.rig.inner_controllers`),
    or, for parameters no stored design matches, one designed afresh."""
    found = stored_controller(params)
    if found is not None:
        (a, b, c, d), _, _ = found
    else:
        from .inner_loop import synthesize_hinf_controller   # python-control, to design one

        k_d, _ = synthesize_hinf_controller(params)
        a, b, c, d = k_d.A, k_d.B[:, 0], k_d.C[0, :], k_d.D[0, 0]
    return (np.ascontiguousarray(a, dtype=float), np.ascontiguousarray(b, dtype=float),
            np.ascontiguousarray(c, dtype=float), float(d))

def _check_input(in_xam, limit):
    arr = np.asarray(in_xam, dtype=float)
    if arr.ndim != 1:
        raise ValueError(f"in_xam: expected a 1-D array of samples, got shape {arr.shape}")
    if arr.size == 0:
        raise ValueError("in_xam: empty input")
    if not np.all(np.isfinite(arr)):
        raise ValueError("in_xam: contains NaN or infinite values")
    peak = float(np.max(np.abs(arr)))
    if peak > limit:
        raise OutOfRange(f"in_xam: |in_xam| reaches {peak * 1e3:.2f} mm, beyond the accepted "
                         f"{limit * 1e3:.1f} mm; inputs are in metres")
    return np.ascontiguousarray(arr)


@dataclass
class PhysicsRecord:
    """Everything inside one simulated run (for the system description and tests, not algorithms)."""

    x_am: np.ndarray       # encoder reading, m
    states: np.ndarray     # (n, 8) state at the start of each sample, columns STATE_NAMES
    v3m: np.ndarray        # analog-loop command, V
    p_s: np.ndarray        # supply pressure, Pa


class Rig:
    """The electrohydraulic rig as hardware: command in, encoder reading out.

    ``Rig(seed=0).run(in_xam)`` starts at rest at x = 0 and returns the measured ``x_am`` (m) of
    the same length as ``in_xam`` (m, sampled at 2 kHz). ``advance`` continues from where the last
    call stopped (for controllers that run online block by block); ``reset`` returns to rest.
    Building a rig designs its inner H-infinity loop on the parameters (some seconds, cached per
    parameter set within a process).

    Parameters
    ----------
    seed : int, numpy.random.SeedSequence or numpy.random.Generator, optional
        Seed of the encoder noise and of the supply pressure variation, drawn as the rig runs
        (``reset`` does not restart them). Default 0.
    params : dict, optional
        Rig parameters, ``name -> value`` in SI units, as from
        :func:`ehlib.rig.params.load_rig_parameters`. Default: ``data/rig_parameters.csv``.
    substeps : int, optional
        Overrides the RK4 substeps per sample (parameter ``substeps``).
    variant : str, optional
        A named rig variant of ``data/rig_variants.csv`` (``python -m ehlib rigs`` lists them),
        instead of ``params``. ``None`` and ``"as-built"`` are the same rig.

    Returns
    -------
    Rig
        :meth:`run` and :meth:`advance` return the encoder readings ``x_am`` (m), one per sample
        of ``in_xam``.

    Raises
    ------
    ValueError
        ``params`` and ``variant`` given together, an unknown ``variant`` (the message lists the
        known ones), a bad ``substeps``; from :meth:`run`, an input that is not a finite 1-D array
        within :attr:`input_limit` (m).
    RigFault
        (a ``RuntimeError``) from :meth:`run` and :meth:`advance`, when the simulation diverges
        or the piston reaches its end stop; ``OutOfRange`` (a ``ValueError``) for a command
        beyond ``input_limit``.

    Examples
    --------
    >>> import numpy as np
    >>> from ehlib.rig.simulator import Rig
    >>> from ehlib.rig import cam
    >>> r = np.tile(cam.reference(9.6e-3), 2)      # two revolutions of the 9.6 mm cam, 0.2 s
    >>> x_am = Rig(seed=0).run(r)
    >>> x_am.shape
    (400,)
    >>> error = np.max(np.abs(r - x_am))
    >>> print(f"peak {x_am.max() * 1e3:.1f} mm, largest error {error * 1e3:.1f} mm")
    peak 9.6 mm, largest error 4.9 mm

    The inner loop alone lags the cam by some milliseconds; the repetitive controller of
    :mod:`ehlib.core.repetitive` removes most of that error. A variant that does not exist:

    >>> Rig(seed=0, variant="no-such-rig")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    ValueError: variant: unknown rig variant 'no-such-rig' (known: as-built, sized, ...)
    """

    def __init__(self, seed=0, params=None, substeps=None, variant=None):
        self._params = resolve_parameters(params, variant)
        if substeps is not None:
            if int(substeps) != substeps or substeps < 1:
                raise ValueError(f"substeps: must be a positive integer, got {substeps}")
            self._params["substeps"] = float(substeps)
        self._p = hydraulics.pack(self._params)
        self._k = inner_controller({k: v for k, v in self._params.items() if k != "substeps"})
        self._rng = np.random.default_rng(seed)
        self._drift = self._params["pressure_drift_rms"] * self._rng.standard_normal()
        self._ripple_phase = self._rng.uniform(0, 2 * math.pi)
        self._k_total = 0
        self.reset()

    @property
    def sample_time(self):
        """Sample time of the rig's input and output, s."""
        return self._params["sample_time"]

    @property
    def input_limit(self):
        """Largest accepted ``|in_xam|``, m."""
        return self._params["input_limit"]

    def reset(self):
        """Bring the rig back to rest at x = 0 (the noise and the pump go on, as on hardware)."""
        self._state = hydraulics.rest_state(self._params["supply_pressure"], self._p)
        self._xi = np.zeros(self._k[0].shape[0])

    def _supply(self, n):
        pr = self._params
        ts = pr["sample_time"]
        phi = _libm.exp(-ts / pr["pressure_drift_time"])
        shocks = self._rng.standard_normal(n) * pr["pressure_drift_rms"] * math.sqrt(1 - phi * phi)
        # d(k) = phi d(k-1) + shock(k), continuing from the last value (an AR(1) filter)
        drift = _ar1(shocks, phi, self._drift)
        self._drift = float(drift[-1])
        t = (self._k_total + np.arange(n)) * ts
        ripple = pr["pressure_ripple"] * _libm.sin(2 * math.pi * pr["pressure_ripple_frequency"] * t
                                                + self._ripple_phase)
        return pr["supply_pressure"] * (1.0 + drift + ripple)

    def _advance(self, in_xam, keep):
        u = _check_input(in_xam, self.input_limit)
        n = u.size
        pr = self._params
        p_supply = self._supply(n)
        noise = pr["encoder_noise"] * self._rng.standard_normal(n)
        x_out = np.empty(n)
        record = np.empty((n if keep else 0, 10))
        n_sub = int(pr["substeps"])
        _loop(self._state, self._xi, u, p_supply, noise, self._p, *self._k,
              pr["sample_time"] / n_sub, n_sub, pr["encoder_resolution"], x_out, record)
        self._k_total += n
        if not np.all(np.isfinite(self._state)):
            raise RigFault("rig: the simulation diverged (state not finite)")
        if np.max(np.abs(x_out)) >= pr["half_stroke"]:
            raise RigFault(f"rig: the piston reached its end stop (|x| >= "
                               f"{pr['half_stroke'] * 1e3:.0f} mm); the run is not valid")
        return x_out, record

    def advance(self, in_xam):
        """Apply ``in_xam`` (m) from the current state on; return the encoder readings (m)."""
        return self._advance(in_xam, keep=False)[0]

    def run(self, in_xam):
        """Start at rest, apply ``in_xam`` (m, 1-D, 2 kHz); return the measured ``x_am`` (m)."""
        self.reset()
        return self.advance(in_xam)


def simulate(in_xam, seed=0, params=None, substeps=None, variant=None):
    """Run the rig from rest and return its insides as a :class:`PhysicsRecord`.

    For the system description (Section 2), the rig variants' facts and physical tests only:
    algorithms use :class:`Rig` (same arguments).
    """
    rig = Rig(seed=seed, params=params, substeps=substeps, variant=variant)
    x_am, rec = rig._advance(in_xam, keep=True)
    return PhysicsRecord(x_am=x_am, states=rec[:, :8], v3m=rec[:, 8], p_s=rec[:, 9])
