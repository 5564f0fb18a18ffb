"""What a result depends on besides its inputs: software versions and the household files.

Read from package metadata and file bytes, never by importing the heavy packages.
"""

from __future__ import annotations

import hashlib
from importlib import metadata
from pathlib import Path

# the packages whose version can change an outcome (physics, perception, numerics) or the schedule
PACKAGES = ("breakfast-cli", "pybullet", "numpy", "opencv-python-headless")


def software_versions() -> dict[str, str | None]:
    """The packages' versions, and how the numerics were chosen (base/numerics.py): a run pinned
    and a run on a machine's native kernels need not agree to the millimetre."""
    from breakfast_cli.base import numerics

    out = {}
    for name in PACKAGES:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = None
    out["numerics"] = numerics.label()
    return out


def file_digest(path) -> str:
    from breakfast_cli.base.yamlio import read_bytes  # the limited reader: a missing file is a one-line error

    return hashlib.sha256(read_bytes(Path(path))).hexdigest()


def household_digests(state) -> dict[str, str]:
    """sha256 of the catalog and scene files a run uses (as house/household.py resolved them: an
    option, an environment variable, the store's or the shipped ones)."""
    return {"catalog": file_digest(state.catalog.source), "scene": file_digest(state.scene_choice.path)}
