"""Bad input across the public API: each case must raise a ValueError that names the argument."""
import numpy as np
import pytest

from ehlib.rig.simulator import Rig
from ehlib.core import ident, lifted, repetitive as rc
from ehlib.experiments import designs
from ehlib.report import paper
from ehlib.rig import cam
from ehlib.core.evaluation import Evaluation, accept, evaluate_input
from ehlib.rig.params import load_rig_parameters
from ehlib.experiments.iteration import perturbation_experiment, run_iteration

A = np.array([1.0, -0.5])
B = np.array([0.5, 0.2])
LTI = ident.ARXModel(A=A, B=B, delay=1)
CTRL = rc.RepetitiveController(LTI, period=20)
UNSTABLE_PLANT = ident.random_periodic_arx(50, 2, 2, delay=1, variation=1.5, seed=3)
UNSTABLE_CTRL = rc.RepetitiveController(UNSTABLE_PLANT.mean_model(), period=50)
Z = np.zeros(100)

CASES = [
    # (description, call, argument named in the message)
    ("rig: NaN", lambda: Rig(seed=0).run(np.array([0.0, np.nan])), "in_xam"),
    ("rig: 2-D", lambda: Rig(seed=0).run(np.zeros((5, 2))), "in_xam"),
    ("rig: beyond range", lambda: Rig(seed=0).run(np.full(5, 1.0)), "in_xam"),
    ("rig: substeps", lambda: Rig(seed=0, substeps=0), "substeps"),
    ("params: unknown", lambda: load_rig_parameters(mass=1.0), "mass"),
    ("params: NaN", lambda: load_rig_parameters(moving_mass=float("nan")), "moving_mass"),
    ("cam: N", lambda: cam.reference(N=2.5), "N"),
    ("cam: peak in mm", lambda: cam.reference(peak=11.4), "peak"),
    ("cam: width", lambda: cam.reference(width=0), "width"),
    ("excitation: hold", lambda: ident.held_uniform(10, 1e-4, hold=0), "hold"),
    ("excitation: amplitude", lambda: ident.held_uniform(10, -1.0), "amplitude"),
    ("excitation: n", lambda: ident.held_uniform(0, 1e-4), "n"),
    ("fit_arx: lengths", lambda: ident.fit_arx(Z, Z[:50], 1, 1, 1), "u, y"),
    ("fit_arx: NaN", lambda: ident.fit_arx(np.full(100, np.nan), Z, 1, 1, 1), "u"),
    ("fit_arx: order", lambda: ident.fit_arx(Z, Z, -1, 1, 1), "na"),
    ("fit_arx: delay", lambda: ident.fit_arx(Z, Z, 1, 1, 1.5), "delay"),
    ("fit_arx: too short", lambda: ident.fit_arx(Z[:5], Z[:5], 3, 3, 1), "u, y"),
    ("periodic: not whole periods", lambda: ident.fit_periodic_arx(Z[:99], Z[:99], 20, 1, 1, 1),
     "u, y"),
    ("periodic: period", lambda: ident.fit_periodic_arx(Z, Z, 2.5, 1, 1, 1), "period"),
    ("periodic: too few cycles", lambda: ident.fit_periodic_arx(Z, Z, 50, 2, 2, 1), "u, y"),
    ("periodic: window", lambda: ident.fit_periodic_arx(Z, Z, 20, 1, 1, 1, window=15), "window"),
    ("stats: period", lambda: ident.prediction_error_stats(LTI, Z[:99], Z[:99], 20), "period"),
    ("tf: dt", lambda: LTI.to_tf(0.0), "dt"),
    ("zpetc: A[0]", lambda: rc.zpetc([2.0, 0.1], B, 1), "A"),
    ("zpetc: B zero", lambda: rc.zpetc(A, [0.0, 0.0], 1), "B"),
    ("controller: period", lambda: rc.RepetitiveController(LTI), "period"),
    ("controller: model", lambda: rc.RepetitiveController("model", period=20), "model"),
    ("controller: scheduling", lambda: rc.RepetitiveController(LTI, 20, scheduling="x"),
     "scheduling"),
    ("controller: no horizon", lambda: rc.RepetitiveController(LTI, period=6), "model"),
    ("loop: r_delta shape", lambda: rc.run_repetitive(rc.model_plant(LTI, 20), CTRL, Z[:21], 1),
     "r_delta"),
    ("loop: feedforward", lambda: rc.run_repetitive(rc.model_plant(LTI, 20), CTRL, Z[:20], 1,
                                                    feedforward=Z[:19]), "feedforward"),
    ("loop: n_cycles", lambda: rc.run_repetitive(rc.model_plant(LTI, 20), CTRL, Z[:20], 0),
     "n_cycles"),
    ("metrics: shape", lambda: rc.tracking_metrics(Z), "error"),
    ("metrics: last", lambda: rc.tracking_metrics(np.zeros((3, 20)), last=4), "last"),
    ("lifted: unstable design", lambda: lifted.require_stable(UNSTABLE_CTRL, UNSTABLE_PLANT),
     "controller"),
    ("lifted: other period", lambda: lifted.monodromy(
        CTRL, ident.PeriodicARXModel.from_lti(LTI, 21)), "plant"),
    ("perturbation: NaN nominal", lambda: perturbation_experiment(
        Rig(seed=0), np.full(200, np.nan)), "in_nom"),
    ("paper: unknown quantity", lambda: paper.reported("speed"), "quantity"),
    ("iteration: design", lambda: run_iteration(1, None, np.zeros(200), 2, design="other"),
     "design"),
    ("design: steps", lambda: designs.Design("x", "", "learning", steps=((0.5, 2.5),)), "steps"),
    ("design: method", lambda: designs.Design("x", "", "other"), "method"),
    ("design: mu", lambda: designs.Design("x", "", "learning", mu=0.0), "mu"),
    ("design: online gain", lambda: designs.Design("x", "", "learning", online=2.0), "online"),
    ("design: online negative", lambda: designs.Design("x", "", "learning", online=-0.1),
     "online"),
    ("design: online_forget", lambda: designs.Design("x", "", "learning", online_forget=0.0),
     "online_forget"),
    ("design: rho", lambda: designs.Design("x", "", "learning", rho=-1.0), "rho"),
    ("design: cycles", lambda: designs.Design("x", "", "repetitive", cycles=10), "cycles"),
    ("design: evaluation", lambda: designs.Design("x", "", "learning", evaluation_cycles=0),
     "evaluation_cycles"),
    ("design: order", lambda: designs.Design("x", "", "learning", order=1.5), "order"),
    ("accept: batch", lambda: accept(None, Evaluation(np.zeros((4, 3)), Z[:3], Z[:3]), batch=0),
     "batch"),
    ("accept: k", lambda: accept(None, Evaluation(np.zeros((4, 3)), Z[:3], Z[:3]), k="2"), "k"),
    ("evaluation: batch", lambda: Evaluation(np.zeros((4, 3)), Z[:3], Z[:3]).standard_error(
        batch=0), "batch"),
    ("evaluation: cycles", lambda: evaluate_input(Rig(seed=0), Z[:200], Z[:200],
                                                  cycles=0), "cycles"),
    ("perturbation: x_nom", lambda: perturbation_experiment(Rig(seed=0), np.zeros(200),
                                                            x_nom=Z[:50]), "x_nom"),
]


@pytest.mark.parametrize("call, argument", [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_bad_input_raises_a_clear_value_error(call, argument):
    with pytest.raises(ValueError) as info:
        call()
    assert str(info.value).startswith(argument + ":"), str(info.value)
