"""Write requirements.lock from the environment this runs in (every installed distribution but
ehlib itself and the installer, at its exact version). Run after a deliberate upgrade:
``.venv/bin/python scripts/lock.py``, then re-execute the book (``make book``)."""
import pathlib
from importlib import metadata

ROOT = pathlib.Path(__file__).resolve().parents[1]
LOCK = ROOT / "requirements.lock"
SKIP = {"ehlib", "pip", "setuptools", "wheel"}


def main():
    header = [l for l in LOCK.read_text().splitlines() if l.startswith("#")] if LOCK.exists() else []
    pins = sorted({f"{d.metadata['Name']}=={d.version}" for d in metadata.distributions()
                   if d.metadata["Name"].lower() not in SKIP}, key=str.lower)
    LOCK.write_text("\n".join(header + pins) + "\n")
    print(f"wrote {LOCK.name}: {len(pins)} packages")


if __name__ == "__main__":
    main()
