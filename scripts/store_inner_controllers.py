"""Store the as-built inner H-infinity controller of every rig variant: data/inner_controllers.json.

The inner loop is part of the hardware: a real rig runs the controller that was designed once and
then implemented, whatever computer later runs the experiments. Synthesising it anew on every
machine made the simulated rig itself depend on the BLAS kernels of the CPU (the Riccati solutions
differ in their last digits, and the rest of the book inherits that). This script designs each
variant's controller (:func:`ehlib.rig.inner_loop.synthesize_hinf_controller`) and writes it with
full-precision floats; :class:`Rig` then runs the stored one. Chapter 2 synthesises the
as-built controller again and compares it with the stored one.

Run: ``python scripts/store_inner_controllers.py`` (a few seconds).
"""
import json

from ehlib.rig import inner_controllers, inner_loop
from ehlib.rig.simulator import Rig
from ehlib.rig.params import load_rig_parameters, rig_variants


def main():
    entries = [inner_loop.controller_entry(name, load_rig_parameters(variant=name))
               for name in rig_variants()]
    data = {"format": inner_controllers.CONTROLLER_FORMAT,
            "about": "as-built discrete inner H-infinity controllers K(z) = C (zI - A)^-1 B + D "
                     "from e (m) to v3m (V), one per rig variant, written by "
                     "scripts/store_inner_controllers.py; a rig whose design parameters and "
                     "weights equal an entry's runs that entry",
            "controllers": entries}
    inner_controllers.CONTROLLER_FILE.write_text(json.dumps(data, indent=1) + "\n")
    for e in entries:
        print(f"{e['variant']:<12s} gamma = {e['gamma']:.4f}, {len(e['A'])} states")


if __name__ == "__main__":
    main()
