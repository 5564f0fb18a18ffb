"""Where the shipped data lives: data/ and sim_scenes/ beside the package."""

from __future__ import annotations

import os
from pathlib import Path

from breakfast_cli.base.errors import BreakfastError

ROOT = Path(__file__).resolve().parents[2]  # the checkout: breakfast_cli/house/resources.py
DATA_DIR = ROOT / "data"
SCENES_DIR = ROOT / "sim_scenes"
PRESETS_DIR = DATA_DIR / "breakfasts"
DEFAULT_CATALOG = DATA_DIR / "objects.yaml"
DEFAULT_SCENE = SCENES_DIR / "household.yaml"


def is_file(path) -> bool:
    """Path.is_file() that says False, not OSError, for a name too long or otherwise unusable."""
    try:
        return Path(path).is_file()
    except (OSError, ValueError):
        return False


def preset_names() -> list[str]:
    return sorted(p.stem for p in PRESETS_DIR.glob("*.yaml"))


def preset_path(name_or_path: str) -> Path:
    """A shipped preset by name (paper-7) or any YAML file by path."""
    if name_or_path in preset_names():
        return PRESETS_DIR / f"{name_or_path}.yaml"
    path = Path(name_or_path)
    if os.path.lexists(path) and not os.path.isdir(path):
        return path  # a FIFO or a dangling link too: the reader says what is wrong with it
    names = ", ".join(preset_names())
    raise BreakfastError(f"unknown preset or file '{name_or_path[:80]}' (presets: {names})")


# --household NAME -> its scene; house.household.resolve_scene_path is the one place it is resolved
HOUSEHOLDS = {"tidy": SCENES_DIR / "household.yaml", "cluttered": SCENES_DIR / "household_cluttered.yaml"}


def household_label(scene_source) -> str:
    """'tidy' or 'cluttered' for a shipped household, else the scene file's path."""
    try:
        resolved = Path(scene_source).resolve()
    except (OSError, ValueError):
        return str(scene_source)
    for name, path in HOUSEHOLDS.items():
        if resolved == path.resolve():
            return name
    return str(scene_source)


