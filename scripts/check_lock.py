"""Check that the environment this runs in has exactly the versions of requirements.lock.

Exit status 1, with the differences listed, if any locked package is missing or at another
version. Run by ``make env`` after the install.
"""
import pathlib
import re
import sys
from importlib import metadata

LOCK = pathlib.Path(__file__).resolve().parents[1] / "requirements.lock"


def differences(lock_text):
    """``[(name, locked, installed or None)]`` for every locked package not as locked."""
    out = []
    for line in lock_text.splitlines():
        m = re.fullmatch(r"([A-Za-z0-9_.\-]+)==(\S+)", line.strip())
        if not m:
            continue
        name, version = m.groups()
        try:
            installed = metadata.version(name)
        except metadata.PackageNotFoundError:
            installed = None
        if installed != version:
            out.append((name, version, installed))
    return out


def main():
    diff = differences(LOCK.read_text())
    for name, locked, installed in diff:
        print(f"{name}: locked {locked}, installed {installed or 'none'}")
    if diff:
        sys.exit(f"the environment is not the one of {LOCK.name} ({len(diff)} differences)")
    print(f"environment as locked in {LOCK.name}")


if __name__ == "__main__":
    main()
