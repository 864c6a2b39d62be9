"""The rig's exact linear periodic model about a nominal input: what only a simulator has.

The paper identifies its linear periodic model from perturbation data (eq. 13). A simulator can
do what no experiment can: linearise the deterministic rig about the orbit the nominal input
reaches (:func:`ehlib.rig.linearisation.linearise`, 18 states: 8 physical, 10 of the inner
controller) and write the result in the per-point ARX form of eq. (8) that a perfect
identification would find (:func:`ehlib.core.ident.identify_state_space`: unlimited data, no
nonlinearity, no drift, a noise floor far below the encoder's). The book uses it to tell the
method's own limit from the limits of identifying 37 parameters a point from noisy data.
"""
from __future__ import annotations

from ..core import ident
from ..rig.linearisation import deterministic, linearise


def exact_model(in_nom, params=None, variant=None, na=18, nb=None, delay=None, dt=None):
    """The rig's exact linear periodic model about ``in_nom`` in per-point ARX form (eq. 8):
    ``(model, loop)``, the :class:`~ehlib.core.ident.PeriodicARXModel` and the
    :class:`~ehlib.rig.linearisation.LinearisedLoop` it is of.

    Parameters
    ----------
    in_nom : array_like, shape (N,)
        The nominal input, one period, m.
    params, variant : optional
        The rig (:class:`ehlib.rig.simulator.Rig`), made deterministic.
    na, nb : int, optional
        The orders of A and B (default 18, the paper's, and ``na``).
    delay : int, optional
        The delay d (default: the linearisation's own, :func:`ehlib.core.ident.markov_delay`).
    dt : float, optional
        The sample time kept in the model (default the rig's).

    Returns
    -------
    model : PeriodicARXModel
        The ARX form, with ``dt`` and units ``("m", "m")``.
    loop : LinearisedLoop
        The linearisation.

    Raises
    ------
    ValueError
        From :func:`ehlib.rig.linearisation.linearise` (a nominal that reaches no periodic
        orbit) or from the fit.
    """
    loop = linearise(in_nom, params=params, variant=variant)
    d = ident.markov_delay(loop.A, loop.B, loop.C) if delay is None else delay
    model = ident.identify_state_space(loop.A, loop.B, loop.C, na, na if nb is None else nb, d)
    model.dt = deterministic(params, variant)["sample_time"] if dt is None else dt
    model.units = ("m", "m")
    return model, loop
