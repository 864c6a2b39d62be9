"""Store the as-built inner H-infinity controller of every rig variant: data/inner_controllers.json.

The inner loop is part of the hardware: a real rig runs the controller that was designed once and
then implemented, whatever computer later runs the experiments. Synthesising it anew on every
machine made the simulated rig itself depend on the BLAS kernels of the CPU (the Riccati solutions
differ in their last digits, and the rest of the book inherits that). This script designs each
variant's controller (:func:`ehlib.rig.inner_loop.synthesize_hinf_controller`) and writes it with
full-precision floats; :class:`Rig` then runs the stored one. Chapter 2 synthesises the
as-built controller again and compares it with the stored one.

Run: ``python scripts/store_inner_controllers.py`` (a few seconds): the variants already stored
are kept as they are (the hardware as built), the others designed; ``--redesign`` designs all.
"""
import argparse
import json

from ehlib.rig import inner_controllers, inner_loop
from ehlib.rig.params import load_rig_parameters, rig_variants


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--redesign", action="store_true",
                        help="design every variant's controller again (default: keep the stored "
                             "ones, the hardware as built, and design only the variants missing)")
    args = parser.parse_args()
    path = inner_controllers.CONTROLLER_FILE
    stored = {} if args.redesign or not path.is_file() else {
        e["variant"]: e for e in json.loads(path.read_text())["controllers"]}
    entries = []
    for name in rig_variants():
        params = load_rig_parameters(variant=name)
        kept = stored.get(name)
        design_params, weights = inner_controllers.design_key(params, None)
        if kept is not None and kept["design_parameters"] == design_params \
                and kept["weights"] == weights:
            entries.append(kept)
        else:
            entries.append(inner_loop.controller_entry(name, params))
    data = {"format": inner_controllers.CONTROLLER_FORMAT,
            "about": "as-built discrete inner H-infinity controllers K(z) = C (zI - A)^-1 B + D "
                     "from e (m) to v3m (V), one per rig variant, written by "
                     "scripts/store_inner_controllers.py; a rig whose design parameters and "
                     "weights equal an entry's runs that entry",
            "controllers": entries}
    path.write_text(json.dumps(data, indent=1) + "\n")
    for e in entries:
        print(f"{e['variant']:<14s} gamma = {e['gamma']:.4f}, {len(e['A'])} states"
              + ("" if e['variant'] not in stored or e is not stored[e['variant']] else " (kept)"))


if __name__ == "__main__":
    main()
