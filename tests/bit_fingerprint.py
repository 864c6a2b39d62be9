"""The bits of ehlib's numeric path, as one JSON line of SHA-256 digests (``tests/test_same_bits.py``
runs it under other CPU settings and compares): the cam, the rig, an identification, the
designs of eq. (15) and of the learning, their radii and feedforwards, the robustness scalings,
the inner loop's margins, a known answer, and one reproduction of the paper's design.

Every quantity is taken before any rounding to a fixed-point table or the encoder's step, so
that a difference in a last bit shows.

    python -m tests.bit_fingerprint
"""
import hashlib
import json
import warnings

import numpy as np


def _digest(value):
    if isinstance(value, dict):
        return _digest(json.dumps({k: _digest(v) for k, v in sorted(value.items())}))
    if isinstance(value, (list, tuple)):
        return _digest(json.dumps([_digest(v) for v in value]))
    if isinstance(value, str):
        return hashlib.sha256(value.encode()).hexdigest()[:16]
    arr = np.ascontiguousarray(np.asarray(value))
    if arr.dtype == object:
        return _digest(repr(value))
    return hashlib.sha256(arr.tobytes() + str(arr.dtype).encode()).hexdigest()[:16]


def computations():
    """``name -> value`` of every fingerprinted quantity."""
    from ehlib.core import elementary, ident, learning, lifted, repetitive, robustness
    from ehlib.experiments.iteration import identify_periodic, perturbation_experiment
    from ehlib.report import known_answers
    from ehlib.rig import cam, inner_loop
    from ehlib.rig.simulator import Rig
    from ehlib.studies import jobs

    out = {}
    r = cam.reference()
    out["cam"] = r
    rig = Rig(seed=4)
    in_nom = np.tile(0.9 * r, 1)
    data = perturbation_experiment(rig, in_nom, amplitude=300e-6, m_cycle=30, seed=4,
                                   nominal_cycles=10)
    out["rig: nominal output"] = data.x_nom
    out["rig: deviations"] = data.delta_x
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        fit = identify_periodic(data, delay=2, order=4)
    model = fit.periodic
    out["identification: A, B"] = [model.A, model.B]
    controller = repetitive.RepetitiveController(model)
    out["eq. (15): learning gains"] = repetitive.point_learning_gains(model)
    out["eq. (15): frequency gains"] = repetitive.learning_gain(model.B[0], np.linspace(0, 3, 50))
    out["eq. (15): Q"] = repetitive.q_gain(np.linspace(0, 3, 50))
    stability = lifted.lifted_stability(controller)
    out["eq. (16): radius"] = stability.spectral_radius
    r_delta = (r - data.x_nom) * 0.5
    ff, run = repetitive.feedforward(model, r_delta, max_cycles=40, controller=controller)
    out["feedforward"] = [ff, run.error[-1]]
    G = learning.lifted_operator(model)
    law = learning.NormOptimalILC(G, mu=1e-2, step=0.5, basis=learning.harmonic_basis(200, 20))
    out["learning: gain"] = law.gain
    out["learning: radius"] = law.spectral_radius()
    out["robustness: time-scaled"] = robustness.time_scaled(model, 1.2).A
    out["robustness: gain-scaled"] = robustness.gain_scaled(model, 0.8).B
    out["inner loop: margins"] = inner_loop.loop_margins(f_hz=elementary.geomspace(0.1, 999, 300))
    out["known answer: resonance"] = known_answers.varying_stiffness_model(50).A
    out["elementary"] = [elementary.exp(np.linspace(-5, 5, 101)), elementary.log(np.linspace(0.1, 5, 101)),
                         elementary.tanh(np.linspace(-3, 3, 101)), elementary.arctan2(1.0, np.linspace(-2, 2, 101))]
    rows = jobs.seed_job(("paper-output", 0))
    out["reproduction: paper-output, seed 0"] = rows.select_dtypes("number").to_numpy()
    return out


def main():
    import numpy

    from numpy._core._multiarray_umath import __cpu_features__ as features

    hashes = {name: _digest(value) for name, value in computations().items()}
    found = sorted(k for k, v in features.items() if v and k.startswith(("AVX512", "X86_V", "FMA", "AVX2")))
    print(json.dumps({"hashes": hashes, "features": ", ".join(found), "numpy": numpy.__version__}))


if __name__ == "__main__":
    main()
