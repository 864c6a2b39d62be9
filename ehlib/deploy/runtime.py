"""A controller file's controller run sample by sample, as the exported C runs it.

:class:`Runtime` is the Python twin of the C that :mod:`ehlib.deploy.export` writes: the same
arithmetic, term by term in the same order, on the tables of a controller file
(:mod:`ehlib.files.controller_files`); :func:`load_controller` reads such a file into one.
"""
from __future__ import annotations

from ..files.controller_files import StoredController, load_controller_file


class Runtime:
    """A controller file's controller run sample by sample, as the exported C runs it.

    ``step(measured_output)`` is called once a sample, from point 0 of the period after
    construction or :meth:`init`, with the output measured at that sample; it returns the command
    to apply at that sample. For the repetitive law (eq. 15, :mod:`ehlib.files.controller_files`), with
    j = k mod N, the weights W, the preview L and the Q taps q of reach h::

        e(k)     = r[j] - y(k)
        w(k - L) = sum_l W[(k - L) mod N, l] e(k - l)                  (once k >= L)
        u_rep(k) = sum_c q[c] (u_rep + w)(k - N - h + c),  c = 0 .. 2h
        command  = in_nom[j] + (ff[j] + u_rep(k))

    each sum accumulated from its first term to its last, the same additions in the same order
    as :func:`ehlib.core.repetitive.run_repetitive` makes them (with a zero nominal the commands are
    equal to the last bit); samples before the first are zero. The learning law returns
    ``in_nom[j] + ff[j]``.

    Parameters
    ----------
    ctrl : ehlib.files.controller_files.StoredController
        The controller.

    Attributes
    ----------
    k : int
        Samples since :meth:`init`.

    Raises
    ------
    ValueError
        ``ctrl`` of another type.

    Examples
    --------
    >>> import numpy as np
    >>> from ehlib.files.controller_files import StoredController
    >>> from ehlib.deploy.runtime import Runtime
    >>> table = np.array([1.0, 2.0, 3.0])
    >>> c = StoredController("learning", table, 0 * table, 0 * table, 0.5 * table,
    ...                      np.zeros((3, 0)), L=0, q_order=0)
    >>> r = Runtime(c)
    >>> [r.step(0.0) for _ in range(4)]       # in_nom + ff, point by point, then again
    [1.5, 3.0, 4.5, 1.5]
    """

    def __init__(self, ctrl):
        if not isinstance(ctrl, StoredController):
            raise ValueError(f"ctrl: expected a StoredController, got {type(ctrl).__name__}")
        self.law = ctrl.law
        self.N, self.L, self.width = ctrl.period, ctrl.L, ctrl.width
        self.h = ctrl.q_order
        self.ring = self.N + self.h + 1
        self.W = ctrl.W.tolist()
        self.q = ctrl.q[::-1].tolist()
        self.r, self.u_nom = ctrl.reference.tolist(), ctrl.nominal_input.tolist()
        self.ff = ctrl.feedforward.tolist()
        self.init()

    def init(self):
        """Back to point 0 with no history (what ``ehlib_init`` does)."""
        self.k = 0
        self.e = [0.0] * max(self.width, 1)
        self.u_rep = [0.0] * self.ring
        self.w = [0.0] * self.ring

    def step(self, measured_output):
        """The command of this sample from the output measured at it (class docstring)."""
        y = float(measured_output)
        if y != y or y in (float("inf"), float("-inf")):
            raise ValueError(f"measured_output: not finite ({y}) at sample {self.k}")
        k, N = self.k, self.N
        j = k % N
        self.k = k + 1
        if self.law == "learning":
            return self.u_nom[j] + self.ff[j]
        width, ring = self.width, self.ring
        self.e[k % width] = self.r[j] - y
        if k >= self.L:
            kw = k - self.L
            row = self.W[kw % N]
            acc = row[0] * self.e[k % width]
            for l in range(1, width):
                acc = acc + row[l] * self.e[(k + width - l) % width]
            self.w[kw % ring] = acc
        first = k + 1                                   # k - N - h, modulo the ring
        acc = self.q[0] * (self.u_rep[first % ring] + self.w[first % ring])
        for c in range(1, 2 * self.h + 1):
            i = (first + c) % ring
            acc = acc + self.q[c] * (self.u_rep[i] + self.w[i])
        self.u_rep[k % ring] = acc
        return self.u_nom[j] + (self.ff[j] + acc)


def load_controller(path):
    """The controller of a file written by ``python -m ehlib design`` as a :class:`Runtime`:
    ``load_controller(path).step(measured_output) -> command``, once a sample from point 0.

    Parameters
    ----------
    path : str or pathlib.Path
        The controller file (:mod:`ehlib.files.controller_files`).

    Returns
    -------
    Runtime

    Raises
    ------
    ValueError
        The file is missing or not a valid controller file
        (:func:`ehlib.files.controller_files.load_controller_file`).
    """
    return Runtime(load_controller_file(path))
