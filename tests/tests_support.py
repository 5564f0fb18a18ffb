"""Helpers shared by test modules (imported as `tests_support`: pytest puts tests/ on sys.path)."""

from __future__ import annotations

import importlib
import os

import pytest


def require_extra(module: str, extra: str):
    """Import `module`, which one of the package's extras brings (make test installs them all).
    Missing, the test skips with the install line, or fails under CI=true: CI cannot go green by skipping."""
    try:
        return importlib.import_module(module)
    except ImportError:
        why = f"{module} is missing: pip install -e '.[{extra}]' (make install does)"
        if os.environ.get("CI") == "true":
            pytest.fail(why)
        pytest.skip(why, allow_module_level=True)
