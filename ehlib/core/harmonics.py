"""Periodic signals by their harmonics: the part of one period in a band of the period's
harmonics, and its RMS. For the cam at 10 revolutions a second, harmonic h is h x 10 Hz."""
from __future__ import annotations

import numpy as np

from .. import _libm


def _check(signal, low, high):
    signal = np.asarray(signal, dtype=float)
    if signal.ndim != 1 or signal.size < 2 or not np.all(np.isfinite(signal)):
        raise ValueError("signal: expected one period, a finite 1-D array of at least 2 samples")
    top = signal.size // 2
    for name, value in (("low", low), ("high", high)):
        if isinstance(value, bool) or int(value) != value or not 0 <= value <= top:
            raise ValueError(f"{name}: expected a harmonic, an integer in 0 .. {top}, got {value!r}")
    if low > high:
        raise ValueError(f"low: must not exceed high, got {low} > {high}")
    return signal, int(low), int(high)


def harmonic_part(signal, low, high):
    """The part of one period of an N-periodic ``signal`` at harmonics ``low`` .. ``high``
    (inclusive; 0 is the mean), by its discrete Fourier transform: the signal is the sum of its
    parts over disjoint bands.

    >>> import numpy as np
    >>> from ehlib.core.harmonics import harmonic_part
    >>> j = np.arange(20)
    >>> x = 1.0 + np.cos(2 * np.pi * 3 * j / 20) + 0.5 * np.sin(2 * np.pi * 7 * j / 20)
    >>> bool(np.allclose(harmonic_part(x, 2, 5), np.cos(2 * np.pi * 3 * j / 20)))
    True
    """
    signal, low, high = _check(signal, low, high)
    c = np.fft.rfft(signal)
    keep = np.zeros_like(c)
    keep[low:high + 1] = c[low:high + 1]
    return np.fft.irfft(keep, n=signal.size)


def strongest(signal, top=3):
    """The ``top`` strongest harmonics 0 .. N/2 of one period of ``signal`` (0 is the mean; in
    increasing order, ties going to the lower harmonic) and the amplitude of every harmonic
    (``2 |c_h| / N``: the peak of its sinusoid, twice the mean for h = 0).

    >>> import numpy as np
    >>> from ehlib.core.harmonics import strongest
    >>> j = np.arange(20)
    >>> h, amp = strongest(np.sin(2 * np.pi * 3 * j / 20) + 0.5 * np.cos(2 * np.pi * 7 * j / 20), 2)
    >>> h.tolist(), [round(float(a), 4) for a in amp[h]]
    ([3, 7], [1.0, 0.5])
    """
    signal, _, _ = _check(signal, 0, 0)
    if isinstance(top, bool) or int(top) != top or not 1 <= top <= signal.size // 2 + 1:
        raise ValueError(f"top: expected a count in 1 .. {signal.size // 2 + 1}, got {top!r}")
    amplitude = 2 * _libm.cabs(np.fft.rfft(signal)) / signal.size
    order = np.argsort(-amplitude, kind="stable")[:int(top)]
    return np.sort(order), amplitude


def band_rms(signal, low, high):
    """RMS of :func:`harmonic_part` (the same units as ``signal``).

    >>> import numpy as np
    >>> from ehlib.core.harmonics import band_rms
    >>> j = np.arange(20)
    >>> round(band_rms(np.sin(2 * np.pi * 3 * j / 20), 3, 3), 4)     # 1 / sqrt(2)
    0.7071
    """
    return float(np.sqrt(np.mean(np.square(harmonic_part(signal, low, high)))))


def band_rms_hz(signal, sample_time, bands):
    """:func:`band_rms` of one period of ``signal`` in each frequency band ``(low, high)`` Hz of
    ``bands``: the harmonics h of the period (at ``h / (N sample_time)`` Hz) with
    ``low <= f < high`` (0 where a band holds none). The squares of disjoint bands that cover
    every harmonic add up to the signal's mean square.

    >>> import numpy as np
    >>> from ehlib.core.harmonics import band_rms_hz
    >>> j = np.arange(200)                           # 200 samples at 2 kHz: harmonic h at 10 h Hz
    >>> x = np.sin(2 * np.pi * 3 * j / 200) + np.sin(2 * np.pi * 12 * j / 200)
    >>> [round(v, 4) for v in band_rms_hz(x, 0.5e-3, [(0, 55), (55, 205), (205, np.inf)])]
    [0.7071, 0.7071, 0.0]
    """
    signal = np.asarray(signal, dtype=float)
    if signal.ndim != 1 or signal.size < 2:
        raise ValueError("signal: expected one period, a 1-D array of at least 2 samples")
    if not (np.isfinite(sample_time) and sample_time > 0):
        raise ValueError(f"sample_time: must be a positive time in s, got {sample_time!r}")
    top = signal.size // 2
    span = signal.size * float(sample_time)          # the period, s: harmonic h at h / span Hz
    out = []
    for low, high in bands:
        if not low < high:
            raise ValueError(f"bands: expected (low, high) with low < high, got {(low, high)!r}")
        first = max(int(np.ceil(low * span - 1e-9)), 0)
        last = top if not np.isfinite(high) else min(int(np.ceil(high * span - 1e-9)) - 1, top)
        out.append(0.0 if first > last else band_rms(signal, first, last))
    return out
