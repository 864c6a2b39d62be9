"""Every stability figure by its right name, and a verdict that rounding cannot decide.

Two different radii say whether a design converges:

* the **lifted closed-loop spectral radius** of the repetitive controller of eq. (15) on a plant
  model: the spectral radius of the monodromy matrix of the loop over one period, the test of
  eq. (16) (:func:`ehlib.core.lifted.lifted_stability`);
* the **trial-to-trial spectral radius** of the norm-optimal learning: the spectral radius of the
  map of the learnt input from one trial to the next on a plant model
  (:meth:`ehlib.core.learning.NormOptimalILC.spectral_radius`), restricted to the learning band when
  there is one. It is the trial domain's counterpart of eq. (16), not eq. (16). Without a band it
  is 1 up to rounding (the directions the model cannot move are never corrected and never decay),
  so it decides nothing: only a band makes it a check.

A radius is judged with a stated margin: ``stable`` below ``1 - margin``, ``unstable`` above
``1 + margin``, ``undecided`` in between (a radius 1e-7 from 1 is rounding and model error, not a
verdict). The margin is the relative model error the verdict is meant to survive; the default
:data:`MARGIN` is 2%.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import learning, repetitive
from .checks import instance, number
from .ident import ARXModel, PeriodicARXModel
from .learning import NormOptimalILC
from .lifted import lifted_stability

#: The default margin of a verdict: stable only below 1 - MARGIN.
MARGIN = 0.02
REPETITIVE = "lifted closed-loop spectral radius of the repetitive controller of eq. (15) (eq. 16)"
LEARNING = "trial-to-trial spectral radius of the norm-optimal learning"


def verdict(radius, margin=MARGIN):
    """``"stable"`` if ``radius < 1 - margin``, ``"unstable"`` if ``radius > 1 + margin``, else
    ``"undecided"``.

    Parameters
    ----------
    radius : float
        A spectral radius, >= 0 (infinity for a loop that could not be evaluated).
    margin : float, optional
        In [0, 1) (default :data:`MARGIN`).

    Returns
    -------
    str
        The verdict.

    Raises
    ------
    ValueError
        ``radius`` negative or NaN, ``margin`` outside [0, 1).

    Examples
    --------
    >>> from ehlib.core.stability import verdict
    >>> verdict(0.95), verdict(1 - 1e-7), verdict(1.5)
    ('stable', 'undecided', 'unstable')
    """
    margin = number("margin", margin, low=0, high=1, high_open=True)
    if isinstance(radius, bool) or not isinstance(radius, (int, float, np.floating)) \
            or np.isnan(radius) or radius < 0:
        raise ValueError(f"radius: expected a number >= 0, got {radius!r}")
    if radius < 1 - margin:
        return "stable"
    if radius > 1 + margin:
        return "unstable"
    return "undecided"


def radius_text(radius):
    """A radius as a reader can tell it from 1: ``0.4521``, or ``1 - 1.2e-07`` near 1.

    Parameters
    ----------
    radius : float
        The radius.

    Returns
    -------
    str
        Four decimals, or the distance from 1 in scientific notation within 0.001 of 1.

    Raises
    ------
    ValueError
        ``radius`` not a number.

    Examples
    --------
    >>> from ehlib.core.stability import radius_text
    >>> radius_text(0.45213), radius_text(1 - 1.2e-7), radius_text(1 + 1e-6), radius_text(1.0)
    ('0.4521', '1 - 1.2e-07', '1 + 1e-06', '1 exactly')
    """
    if isinstance(radius, bool) or not isinstance(radius, (int, float, np.floating)) \
            or np.isnan(radius):
        raise ValueError(f"radius: expected a number, got {radius!r}")
    radius = float(radius)
    if radius == 1.0:
        return "1 exactly"
    if abs(radius - 1) < 1e-3:
        return f"1 {'-' if radius < 1 else '+'} {abs(radius - 1):.2g}"
    return f"{radius:.4f}"


@dataclass
class Radius:
    """One stability figure of one design on one plant model, with its verdict.

    ``law`` is ``"repetitive"`` or ``"learning"``; ``name`` what the number is (:data:`REPETITIVE`
    or :data:`LEARNING`, with the band); ``on`` the model it was computed on (a file name);
    ``value`` the radius; ``margin`` the margin of the verdict; ``note`` what the verdict
    depends on, when anything.
    """

    law: str
    name: str
    on: str
    value: float
    margin: float
    note: str = ""

    @property
    def verdict(self):
        return verdict(self.value, self.margin)

    def text(self):
        """One line: the name, the model, the radius and the verdict with its margin."""
        line = (f"{self.name} on {self.on}: {radius_text(self.value)}: {self.verdict} "
                f"(margin {self.margin:g})")
        return line + (f"; {self.note}" if self.note else "")

    def as_dict(self):
        return {"law": self.law, "name": self.name, "on": self.on,
                "radius": float(self.value) if np.isfinite(self.value) else None,
                "margin": self.margin, "verdict": self.verdict, "note": self.note}


def repetitive_radius(controller, plant=None, on="the model", margin=MARGIN):
    """The lifted closed-loop radius (eq. 16) of ``controller`` on ``plant`` as a :class:`Radius`.

    Parameters
    ----------
    controller : ehlib.core.repetitive.RepetitiveController
        The controller of eq. (15).
    plant : ehlib.core.ident.PeriodicARXModel, optional
        The plant model (default the controller's own model).
    on : str, optional
        The plant model's name, for the message.
    margin : float, optional
        The verdict's margin (default :data:`MARGIN`).

    Returns
    -------
    Radius

    Raises
    ------
    ValueError
        From :func:`ehlib.core.lifted.lifted_stability` (a controller or plant of another type, or
        another period), or a margin outside [0, 1).

    Examples
    --------
    >>> import numpy as np
    >>> from ehlib.core import ident, repetitive, stability
    >>> model = ident.ARXModel(A=np.array([1.0, -0.5]), B=np.array([0.5, 0.25]), delay=1)
    >>> c = repetitive.RepetitiveController(model, period=20)
    >>> r = stability.repetitive_radius(c, on="m.json")
    >>> round(r.value, 4), r.verdict
    (0.0758, 'stable')
    """
    number("margin", margin, low=0, high=1, high_open=True)
    value = lifted_stability(controller, plant).spectral_radius
    return Radius(law="repetitive", name=REPETITIVE, on=str(on), value=float(value),
                  margin=float(margin))


def learning_radius(law, G=None, on="the model", margin=MARGIN):
    """The trial-to-trial radius of a norm-optimal learning ``law`` on the plant operator ``G``.

    Parameters
    ----------
    law : ehlib.core.learning.NormOptimalILC
        The learning law (its band, if it has one, restricts the map).
    G : array_like, shape (N, N), optional
        The plant's lifted operator (:func:`ehlib.core.learning.lifted_operator`; default the law's).
    on : str, optional
        The plant model's name.
    margin : float, optional
        The verdict's margin.

    Returns
    -------
    Radius
        Named with the band (or, without one, with the note that it decides nothing).

    Raises
    ------
    ValueError
        ``law`` not a :class:`~ehlib.core.learning.NormOptimalILC`, ``G`` of another shape, or a
        margin outside [0, 1).

    Examples
    --------
    >>> import numpy as np
    >>> from ehlib.core import ident, learning, stability
    >>> model = ident.ARXModel(A=np.array([1.0, -0.5]), B=np.array([0.5, 0.25]), delay=1)
    >>> G = learning.lifted_operator(model, 40)
    >>> banded = learning.NormOptimalILC(G, basis=learning.harmonic_basis(40, 5))
    >>> r = stability.learning_radius(banded, 1.1 * G)
    >>> r.name, r.verdict
    ('trial-to-trial spectral radius of the norm-optimal learning in harmonics 0-5', 'stable')
    """
    instance("law", law, NormOptimalILC)
    number("margin", margin, low=0, high=1, high_open=True)
    value = law.spectral_radius(G)
    if law.basis is None:
        return Radius(law="learning", name=LEARNING + " (no band)", on=str(on),
                      value=float(value), margin=float(margin),
                      note="without a band the directions the model cannot move never decay "
                           "and the radius is 1 up to rounding: give a band (--band H)")
    harmonics = (law.basis.shape[1] - 1) // 2
    return Radius(law="learning", name=f"{LEARNING} in harmonics 0-{harmonics}", on=str(on),
                  value=float(value), margin=float(margin))


def check_model(model, period=None, mu=1e-2, step=0.5, plants=None, band=None, margin=None,
                q_order=4, name="the model"):
    """The stability checks of the controllers designed on ``model``, by their names
    (:mod:`ehlib.core.stability`), on the model and on each of ``plants``.

    The periodic repetitive controller of eq. (15) (:class:`ehlib.core.repetitive.RepetitiveController`,
    Q of order ``q_order``): its lifted closed-loop spectral radius (eq. 16). The norm-optimal
    learning (penalty ``mu``, ``step``, :class:`ehlib.core.learning.NormOptimalILC`), restricted to
    the harmonics 0 .. ``band`` when given: its trial-to-trial spectral radius (without a band 1
    up to rounding, so ``undecided``). Each verdict is ``stable`` below ``1 - margin``,
    ``unstable`` above ``1 + margin``, else ``undecided``. On the model itself this is not a
    proof on the plant: check on a model fitted on another log too (``plants``).

    Parameters
    ----------
    model : ehlib.PeriodicARXModel or ehlib.ARXModel
        The model to design on and check.
    period : int, optional
        The period, for a time-invariant model.
    mu, step : float, optional
        Input penalty and step of the norm-optimal learning.
    plants : dict of str to model, optional
        Other models of the machine by name, checked on too.
    band : int, optional
        The learning band.
    margin : float, optional
        The verdicts' margin (default :data:`ehlib.core.stability.MARGIN`).
    q_order : int, optional
        The Q filter's order (4).
    name : str, optional
        The model's name in the results.

    Returns
    -------
    dict
        ``period, na, nb, delay, margin, radii`` (a list of :class:`ehlib.core.stability.Radius`),
        ``repetitive_radius``, ``learning_radius`` (on the model itself) and
        ``repetitive_stable``, ``learning_convergent`` (their verdicts are ``stable``).

    Raises
    ------
    ValueError
        A time-invariant model without ``period``, a plant of another period, bad settings.
    """
    margin = MARGIN if margin is None else margin
    if isinstance(model, ARXModel):
        if period is None:
            raise ValueError("period: a time-invariant model needs the period to be checked")
        model = PeriodicARXModel.from_lti(model, int(period))
    plants = {} if plants is None else dict(plants)
    for key, plant in plants.items():
        if isinstance(plant, ARXModel):
            plants[key] = PeriodicARXModel.from_lti(plant, model.period)
    controller = repetitive.RepetitiveController(model, q_order=q_order)
    basis = None if band is None else learning.harmonic_basis(model.period, band)
    law = learning.NormOptimalILC(learning.lifted_operator(model), mu=mu, step=step, basis=basis)
    radii = [repetitive_radius(controller, None, name, margin)]
    radii += [repetitive_radius(controller, p, key, margin) for key, p in plants.items()]
    radii.append(learning_radius(law, None, name, margin))
    radii += [learning_radius(law, learning.lifted_operator(p), key, margin)
              for key, p in plants.items()]
    rc, ilc = radii[0], radii[1 + len(plants)]
    return {"period": model.period, "na": model.na, "nb": model.nb, "delay": model.delay,
            "margin": margin, "radii": radii, "repetitive_radius": rc.value,
            "repetitive_stable": rc.verdict == "stable", "learning_radius": ilc.value,
            "learning_convergent": ilc.verdict == "stable"}
