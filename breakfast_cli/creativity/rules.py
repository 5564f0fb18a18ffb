"""The learned ``is_required`` knowledge graph (paper, "Creating New Breakfast Options").

For every food ``i`` seen in memory we look only at the ``r`` stored setups that
contain it, and learn two requirements, one over utensils and one over other
foods, by the same procedure:

1. No-X check.  If some setup holds ``i`` with no utensil (P(i|no_utensil) > 0),
   ``i`` needs no utensil: the requirement is ``None``.  Likewise for foods.
2. Otherwise take the ``m`` utensils seen in the ``r`` setups and the m x m
   matrix  P(j|l) = #(setups with j and l) / #(setups with l)  (the paper's
   equation over the food-context LVs).  Write ``l -> j`` when P(j|l) = 1:
   whenever ``l`` accompanies ``i``, so does ``j``.
3. Combinations.  Our precise reading of "all the utensil items that are
   independent of other utensils or that are interdependent with other
   utensils, i.e. P(j|l) = 1 and P(l|j) = 1":

   * *interdependent* utensils (``j -> l`` and ``l -> j``) always appear
     together, so they form ONE combination (mutual implication is an
     equivalence relation; each class is a combination);
   * a class is *independent* when none of its members implies a utensil
     outside the class.  A utensil that implies another one-way
     (``l -> j`` but not ``j -> l``) is *dependent* on it: it is neither
     independent nor interdependent, and its class is not a combination
     (it only ever came along with something that already satisfies ``i``).

   So the combinations are the classes at the top of the implication preorder.
   The food needs ONE of them, not all.  Every stored setup satisfies the rule
   it helped learn: any utensil in a setup implies, by following ``->``, a top
   class, all of whose members are then in that setup too.

Worked on the paper's seven breakfasts (data/breakfasts/paper-7.yaml):

* milk is seen with cup, bowl, spoon; bowl <-> spoon, cup alone:
  milk needs {cup} or {bowl, spoon}; milk is seen alone with its cup, so it
  needs no other food.
* cereal needs {bowl, spoon}; among the foods beside it, banana -> milk and
  honey -> milk one-way, milk implies neither: cereal needs {milk}.
* honey is seen with {milk, cup} and {milk, cereal, bowl, spoon}: utensils
  {cup} or {bowl, spoon}; foods: cereal -> milk one-way, so honey needs {milk}
  (the paper: "honey needs milk").  The naive reading, every class a
  combination, would give honey {milk} or {cereal}: it would accept honey
  with cereal and no milk, which the user never showed.
* apple only appears as {apple, orange, banana}: no utensil needed, and
  orange <-> banana: apple needs {orange, banana} -- the kind of
  "imperfect or unconventional" rule the paper's figure points out.

The rules come from the stored data only, so they are personal: with the
unconventional-12 preset cereal is taught as {cereal, bowl} and needs {bowl}
and no milk.  Utensils get no rules ("only needed to accompany the foods"), and
a food never seen in memory has no rule (nothing was learned about it).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from breakfast_cli.house.catalog import Catalog
from breakfast_cli.memory.encoding import encode_many

Combos = tuple[tuple[str, ...], ...]


@dataclass(frozen=True)
class FoodRule:
    """What one food needs: None (nothing) or alternatives, one of which must be present."""

    food: str
    utensils: Combos | None
    foods: Combos | None
    support: int  # r: stored setups containing the food

    def to_json(self) -> dict:
        conv = lambda c: None if c is None else [list(x) for x in c]  # noqa: E731
        return {"utensils": conv(self.utensils), "foods": conv(self.foods)}


def describe(food: str, kind: str, combos: Combos) -> str:
    """'milk needs utensils {cup} or {bowl, spoon}' (kind: 'utensils' | 'foods')."""
    alts = " or ".join("{" + ", ".join(c) + "}" for c in combos)
    return f"{food} needs {kind} {alts}"


@dataclass
class KnowledgeGraph:
    catalog: Catalog
    rules: dict[str, FoodRule]  # food -> rule, in catalog order
    memory: np.ndarray = field(repr=False)  # (n, d) object LVs the rules were learned from

    def to_json(self) -> dict:
        return {"foods": {f: r.to_json() for f, r in self.rules.items()}}

    def requirements(self):
        """(food, kind, combos) for every non-null requirement, in catalog order."""
        for food, rule in self.rules.items():
            for kind in ("utensils", "foods"):
                combos = getattr(rule, kind)
                if combos is not None:
                    yield food, kind, combos

    def failures(self, items) -> list[tuple[str, str, Combos]]:
        """The requirements that a set of items breaks."""
        have = set(items)
        return [
            (food, kind, combos)
            for food, kind, combos in self.requirements()
            if food in have and not any(have.issuperset(c) for c in combos)
        ]

    def is_valid(self, items) -> bool:
        return not self.failures(items)


def _combinations(z: np.ndarray) -> list[np.ndarray]:
    """Top mutual-implication classes of the columns of a 0/1 matrix z (r x m, no empty column).

    Returns a list of index arrays (columns), in order of their first column.
    """
    z = z.astype(np.int64)
    co = z.T @ z  # co[l, j] = #(rows with l and j)
    count = np.diag(co)
    implies = co == count[:, None]  # implies[l, j]: P(j | l) = 1, i.e. l -> j
    mutual = implies & implies.T
    # l is in an independent class when everything it implies is mutual with it.
    top = ~(implies & ~mutual).any(axis=1)
    out, done = [], np.zeros(len(count), dtype=bool)
    for l in np.flatnonzero(top):
        if not done[l]:
            members = np.flatnonzero(mutual[l])
            done[members] = True
            out.append(members)
    return out


def conditional_matrix(z: np.ndarray) -> np.ndarray:
    """P(j | l) for the columns of a 0/1 matrix (r x m): entry [j, l]."""
    z = z.astype(np.float64)
    co = z.T @ z
    count = np.diag(co)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(count[None, :] > 0, co / count[None, :], 0.0)


def learn_rules(memory, catalog: Catalog) -> KnowledgeGraph:
    """The knowledge graph of a memory: a list of item tuples (or Breakfasts, or an (n, d) LV array)."""
    if isinstance(memory, np.ndarray):
        x = (memory > 0.5).astype(np.int8)
    else:
        x = encode_many([getattr(b, "items", b) for b in memory], catalog).astype(np.int8)
    names = catalog.names
    is_food = np.array([o.is_food for o in catalog.objects])
    food_idx, utensil_idx = np.flatnonzero(is_food), np.flatnonzero(~is_food)
    rules: dict[str, FoodRule] = {}
    for i in food_idx:
        rows = x[x[:, i] == 1]
        if len(rows) == 0:
            continue
        req = {}
        for kind, cols in (("utensils", utensil_idx), ("foods", food_idx[food_idx != i])):
            sub = rows[:, cols]
            if (sub.sum(axis=1) == 0).any():  # P(i | no_X) > 0
                req[kind] = None
                continue
            seen = np.flatnonzero(sub.any(axis=0))
            classes = _combinations(sub[:, seen])
            req[kind] = tuple(tuple(names[cols[seen[k]]] for k in c) for c in classes)
        rules[names[i]] = FoodRule(names[i], req["utensils"], req["foods"], int(len(rows)))
    return KnowledgeGraph(catalog, rules, x)
