"""Conceptual-space encoding (paper, "Memory Encoding").

Object LV: one dimension per catalog object, 1 where the object is present.
Food-context LV: the same presence split by kind, (food dims, utensil dims).
decode() is the exact inverse of encode().
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from breakfast_cli.base.errors import BreakfastError
from breakfast_cli.house.catalog import Catalog


@dataclass(frozen=True)
class FoodContextLV:
    food: np.ndarray  # one dim per catalog food, in catalog order
    utensil: np.ndarray  # one dim per catalog utensil, in catalog order


def encode(items, catalog: Catalog) -> np.ndarray:
    """Object LV of a set of item names (validated against the catalog)."""
    lv = np.zeros(len(catalog), dtype=np.float64)
    lv[[catalog.index(i) for i in catalog.canonical(items)]] = 1.0
    return lv


def encode_many(breakfasts, catalog: Catalog) -> np.ndarray:
    """Stack of object LVs, one row per item set."""
    out = np.zeros((len(breakfasts), len(catalog)), dtype=np.float64)
    for row, items in enumerate(breakfasts):
        out[row, [catalog.index(i) for i in items]] = 1.0
    return out


def decode(lv, catalog: Catalog) -> tuple[str, ...]:
    """Item names (catalog order) of a binary object LV; the inverse of encode()."""
    lv = np.asarray(lv)
    if lv.shape != (len(catalog),):
        raise BreakfastError(f"an object LV needs {len(catalog)} dimensions, got shape {lv.shape}")
    if not np.all((lv == 0) | (lv == 1)):
        raise BreakfastError("an object LV must be binary (threshold pseudo-LVs first)")
    return tuple(catalog.names[i] for i in np.flatnonzero(lv))


def food_context(lv, catalog: Catalog) -> FoodContextLV:
    lv = np.asarray(lv)
    kinds = np.array([o.kind for o in catalog.objects])
    return FoodContextLV(food=lv[kinds == "food"].copy(), utensil=lv[kinds == "utensil"].copy())


def from_food_context(ctx: FoodContextLV, catalog: Catalog) -> np.ndarray:
    """Object LV of a food-context LV; the inverse of food_context()."""
    kinds = np.array([o.kind for o in catalog.objects])
    lv = np.zeros(len(catalog), dtype=np.float64)
    lv[kinds == "food"] = ctx.food
    lv[kinds == "utensil"] = ctx.utensil
    return lv
