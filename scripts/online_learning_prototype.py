"""The study behind the headline design's online loop: learning from the previous revolution.

After the headline design's first iteration, the input u* found is run for 120 revolutions on a
fresh rig, either fixed or with an online correction from the last revolution's error,

    u_k = u* + v_k,    v_{k+1} = 0.9 v_k + g L e_k,    L = (G'G + mu ||G||^2 I)^-1 G',

L being the iteration's own norm-optimal gain (:class:`ehlib.core.learning.NormOptimalILC`). The
rig's non-repeatable error at the nose is correlated from one revolution to the next (printed),
so an online loop can follow part of it, as the paper's repetitive controller runs online
(the design: ``online`` and ``online_forget`` in :mod:`ehlib.experiments.designs`, eq. L2 of chapter 6).
Prints, per seed and gain g, the mean per-revolution RMS and maximum error and the
non-repeatable RMS (µm). The same rig noise for every g of a seed.

    python scripts/online_learning_prototype.py [SEED ...]
"""
import sys

import numpy as np

from ehlib.experiments import procedure
from ehlib.rig.simulator import Rig

GAINS = (0.0, 0.3, 0.6)
FORGET = 0.9
CYCLES = 120


def run(seed):
    it = procedure.reproduce(seed=seed, iterations=1).iterations[0]
    u_star, ref, N = it.candidate_input, it.reference, it.reference.size
    for g in GAINS:
        rig = Rig(seed=12345 + seed)
        rig.advance(np.tile(u_star, 8))
        v, errors = np.zeros(N), []
        for _ in range(CYCLES):
            e = ref - rig.advance(u_star + v)
            errors.append(e)
            if g:
                v = FORGET * v + g * (it.law.gain @ e)
        E = 1e6 * np.array(errors)
        dev = E - E.mean(axis=0)
        if g == 0.0:
            nose = dev[:, 60:120]
            corr = [np.corrcoef(nose[:-lag].ravel(), nose[lag:].ravel())[0, 1] for lag in (1, 2, 5)]
            print(f"seed {seed}: nose deviation correlated over revolutions, lag 1/2/5: "
                  + " / ".join(f"{c:.2f}" for c in corr))
        print(f"seed {seed}  g {g:.1f}:  RMS {np.sqrt(np.square(E).mean(axis=1)).mean():5.1f}  "
              f"max {np.abs(E).max(axis=1).mean():5.1f}  non-repeatable {np.sqrt(np.square(dev).mean()):5.1f} um"
              f"  (peak online correction {1e6 * np.abs(v).max():.0f} um)")


if __name__ == "__main__":
    for s in (sys.argv[1:] or ["0", "1", "2"]):
        run(int(s))
