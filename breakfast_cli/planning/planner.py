"""The task planner (paper, "Task Planner"): a breakfast becomes robot steps.

The robot carries one object at a time: for each graspable object it drives
to the kitchen table holding it, looks for it, picks it, drives to the dining
table and places it at a free slot.  Objects it cannot grasp become requests
for the user to fetch them (to their own slot, so the table is laid in full).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

from breakfast_cli.base.errors import BreakfastError
from breakfast_cli.house.catalog import Catalog
from breakfast_cli.house.scene import Scene


@dataclass(frozen=True)
class Step:
    action: str  # navigate | look | pick | place | ask_user
    object: str | None = None
    table: str | None = None
    slot: int | None = None

    def to_json(self) -> dict:
        return {k: v for k, v in asdict(self).items() if v is not None}

    def describe(self) -> str:
        if self.action == "navigate":
            return f"drive to {self.table}"
        if self.action == "look":
            return f"look for the {self.object} on {self.table}"
        if self.action == "pick":
            return f"pick up the {self.object}"
        if self.action == "place":
            return f"place the {self.object} at slot {self.slot} of {self.table}"
        return f"ask the user to bring the {self.object} from {self.table} to slot {self.slot}"


def plan(items, catalog: Catalog, scene: Scene) -> list[Step]:
    """Steps to lay ``items`` on the dining table, grouped by kitchen table to save driving."""
    dining = scene.dining
    items = list(items)
    if len(items) > len(dining.slots):
        raise BreakfastError(f"{len(items)} objects do not fit the {len(dining.slots)} slots of {dining.name}")
    missing = [i for i in items if i not in scene.objects]
    if missing and str(scene.source).startswith("site:"):  # the owner's marks: what each table holds
        raise BreakfastError(
            f"the site {str(scene.source)[5:]} marks no table holding {', '.join(missing)}: add "
            f"{'them' if len(missing) > 1 else 'it'} to a table's holds in its tables.yaml "
            "(sim_scenes/sites/README.md)")
    if missing:
        raise BreakfastError(
            f"the scene {scene.source} has no {', '.join(missing)} on any table: give a scene that places "
            f"{'them' if len(missing) > 1 else 'it'} on a kitchen table with --scene FILE (README: 'Your own household')")
    tables = {i: scene.table_of(i).name for i in items}
    order = list(scene.tables)
    graspable = sorted((i for i in items if catalog.get(i).graspable), key=lambda i: order.index(tables[i]))
    by_user = [i for i in items if not catalog.get(i).graspable]
    steps: list[Step] = []
    for slot, item in enumerate(graspable):
        steps += [
            Step("navigate", table=tables[item]),
            Step("look", object=item, table=tables[item]),
            Step("pick", object=item, table=tables[item]),
            Step("navigate", table=dining.name),
            Step("place", object=item, table=dining.name, slot=slot),
        ]
    for slot, item in enumerate(by_user, start=len(graspable)):
        steps.append(Step("ask_user", object=item, table=tables[item], slot=slot))
    return steps
