"""Time of each stage of the reproduction on this machine (prints figures; not a timed test).

Stages: a rig run (10 s of closed loop), a periodic identification (N = 200, order 18, 100
cycles), a lifted eigenvalue computation (N = 200, order 18), one iteration of the procedure with
the headline (learning) design and with the paper's (four scalings), and, with ``--book``, the book
build from the committed notebooks.
Run: ``python benchmarks/stage_times.py [--book]``
"""
import argparse
import pathlib
import subprocess
import sys
import time

import numpy as np

from ehlib.rig.simulator import Rig
from ehlib.core import ident, lifted, repetitive
from ehlib.experiments import baseline, iteration
from ehlib.rig import cam


def timed(label, func):
    t0 = time.perf_counter()
    out = func()
    print(f"{label:<55s} {time.perf_counter() - t0:7.2f} s", flush=True)
    return out


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--book", action="store_true", help="also time the book build")
    args = parser.parse_args()
    rig = Rig(seed=0)
    rig.run(np.zeros(400))                                     # compile
    timed("rig: 10 s of closed-loop time", lambda: rig.run(np.tile(cam.reference(11.4e-3), 100)))
    model = ident.random_periodic_arx(200, 18, 18, delay=4, seed=0)
    u = np.random.default_rng(1).standard_normal(200 * 100)
    y = model.simulate(u)
    fit = timed("identification: periodic ARX, N=200, order 18, 100 cycles",
                lambda: ident.fit_periodic_arx(u, y, 200, 18, 18, 4))
    ctrl = repetitive.RepetitiveController(fit)
    timed("lifted eigenvalues: N=200, order 18", lambda: lifted.lifted_stability(ctrl))
    base = timed("baseline on the 11.4 mm profile",
                 lambda: baseline.run_baseline(seed=0, amplitudes_mm=(11.4,)))
    case = base.cases[0]
    nominal = iteration.NominalInForce("nominal", case.in_nom, case.evaluation)
    for name in ("learning", "paper-output"):
        timed(f"one iteration, design {name!r}",
              lambda: iteration.run_iteration(1, nominal, case.reference, base.model.delay,
                                              design=name, seed=1))
    if args.book:
        timed("book build from the committed notebooks", lambda: subprocess.run(
            [str(pathlib.Path(sys.executable).with_name("jupyter-book")), "build", ".", "-q"], check=True,
            capture_output=True))


if __name__ == "__main__":
    main()
