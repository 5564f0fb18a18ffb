"""What each button of the page does: the CLI's own library calls, its validation and its lock.

Every function takes the server's Settings and the request's JSON inputs, and returns a
JSON-ready document, or raises BreakfastError with the same one-line message the CLI prints
(``unknown object 'mlik' (did you mean 'milk'?)``).  Each call builds a fresh AppState, as
one CLI command does, so the store's cross-process lock is taken per action and a CLI
command run beside the page either works or gets the CLI's refusal.

    teach         teach NAME --items ...   (with --sim: teach NAME --sim-place ...)
    bring         serve [NAME] [--sim]
    surprise      surprise --explain       (the proposal is remembered, as the CLI does)
    surprise_bring  the pending surprise set up by the robot (surprise --sim), still pending
    accept        surprise accept [--name NAME]
    reject        surprise reject
    forget        memory forget NAME
    memory, stm   memory list, stm show
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from breakfast_cli.base.errors import BreakfastError

MAX_ITEMS = 64  # more than any catalog's objects; a bigger list is refused before it is read


@dataclass
class Settings:
    home: Path | None
    catalog: Path | None = None
    scene: Path | None = None
    household: str | None = None
    sim: bool = False
    robot: str = "realistic"
    robot_seed: int = 0
    seed: int | None = None
    extra: dict = field(default_factory=dict)

    def state(self, sim: bool | None = None):
        """A fresh AppState, as one CLI command gets (with the robot options applied)."""
        from breakfast_cli.sessions.app_state import AppState, apply_sim_options

        state = AppState(self.home, self.catalog, self.scene)
        apply_sim_options(state, self.robot, self.household, True, self.robot_seed,
                          sim=self.sim if sim is None else sim)
        return state


# -- inputs ----------------------------------------------------------------------------------
def text_input(inputs: dict, key: str, required: bool = False) -> str | None:
    value = inputs.get(key)
    if value is None or (isinstance(value, str) and not value.strip() and not required):
        if required:
            raise BreakfastError(f"{key} must not be empty")
        return None
    if not isinstance(value, str):
        raise BreakfastError(f"{key} must be text")
    return value.strip()


def items_input(inputs: dict) -> list[str]:
    items = inputs.get("items")
    if items is None:
        return []
    if not isinstance(items, list) or not all(isinstance(i, str) for i in items):
        raise BreakfastError("items must be a list of object names")
    if len(items) > MAX_ITEMS:
        raise BreakfastError(f"at most {MAX_ITEMS} items")
    return [i.strip() for i in items]


# -- reading -------------------------------------------------------------------------------------
def catalog_doc(settings: Settings) -> dict:
    state = settings.state(sim=False)
    cat = state.catalog
    return {"objects": [{"name": o.name, "kind": o.kind, "graspable": o.graspable} for o in (cat.get(n) for n in cat.names)],
            "sim": settings.sim, "robot": settings.robot, "home": str(state.home)}


def memory_doc(settings: Settings) -> dict:
    from breakfast_cli.memory import surprises

    state = settings.state(sim=False)
    return {"breakfasts": [{**b.to_json(), "origin": b.origin, "source": b.source, "taught_at": b.taught_at}
                           for b in state.memory()],
            "rejected": surprises.load(state.store).rejected}


def stm_doc(settings: Settings) -> dict:
    """As `stm show --json`."""
    from breakfast_cli.memory import stm

    state = settings.state(sim=False)
    short = stm.load(state.store)
    counts = short.counts([b.name for b in state.memory()])
    low = min(counts.values()) if counts else 0
    return {"k": short.k, "next_day": short.next_day, "window": [d.to_json() for d in short.window()],
            "counts": counts, "least_eaten": sorted(n for n, c in counts.items() if c == low)}


def pending_doc(settings: Settings) -> dict:
    from breakfast_cli.memory import surprises

    state = settings.state(sim=False)
    return {"pending": [p.to_json() for p in surprises.load(state.store).pending]}


# -- teach -------------------------------------------------------------------------------------
def check_teach(settings: Settings, inputs: dict):
    """The breakfast to teach, validated before any robot work (as `teach` checks its options)."""
    from breakfast_cli.memory import episodic

    state = settings.state()
    name = episodic.check_name(text_input(inputs, "name") or "")
    items = items_input(inputs)
    if not items:
        raise BreakfastError("choose at least one object to teach")
    if settings.sim:
        from breakfast_cli.perception import teaching

        placed = list(teaching.check_placement(items, state.scene, state.catalog))
        if any(b.name == name for b in state.memory()):
            raise BreakfastError(f"'{name}' is already taught; forget it first to teach it again")
        return state, name, placed
    return state, name, episodic.make_breakfast(name, items, state.catalog)


def teach(checked, show=None) -> dict:
    """teach NAME --items (or, with --sim, --sim-place: what the robot saw is taught);
    ``show(rgb, detections)``: each picture the robot looks at, as it looks (the page's camera)."""
    from breakfast_cli.memory import episodic

    state, name, what = checked
    if isinstance(what, episodic.Breakfast):
        episodic.teach(state.store, state.catalog, [what])
        return {"name": name, "items": list(what.items), "source": "items"}
    from breakfast_cli.gui.live import boxes_doc, jpeg_b64
    from breakfast_cli.sessions.teaching import see_sim_placement

    looked = LookedAt(state.detector(), show)
    opts = state.run_options
    result = see_sim_placement(state.scene, state.catalog, what, 0, looked, robot=opts.robot,
                               robot_seed=opts.robot_seed, camera_correction=opts.correction, site=state.site())
    views = [{"jpeg": jpeg_b64(rgb), **boxes_doc(dets, rgb.shape[1], rgb.shape[0])} for rgb, dets in looked.views]
    doc = {"name": name, "placed": result.placed, "seen": result.seen, "learning_error": result.learning_error,
           "missed": result.missed, "extra": result.extra, "source": "sim", "views": views}
    if not result.seen:
        raise BreakfastError("perception saw no catalog object: nothing taught")
    b = episodic.make_breakfast(name, result.seen, state.catalog, source="sim")
    episodic.teach(state.store, state.catalog, [b])
    doc["items"] = list(b.items)
    return doc


class LookedAt:
    """The robot's detector, unchanged, keeping each image it was shown with its detections
    (what the robot looked at while being taught, for the page)."""

    def __init__(self, detector, show=None):
        self._detector = detector
        self._show = show
        self.views: list = []

    def detect(self, rgb, depth, intrinsics, pose):
        dets = self._detector.detect(rgb, depth, intrinsics, pose)
        self.views.append((rgb.copy(), list(dets)))
        if self._show is not None:
            self._show(rgb, list(dets))
        return dets

    def __getattr__(self, name):
        return getattr(self._detector, name)


# -- bring --------------------------------------------------------------------------------------
def check_bring(settings: Settings, inputs: dict):
    """The breakfast to bring (a name, or None for the least eaten), checked as `serve` checks it."""
    from breakfast_cli.memory import episodic

    state = settings.state()
    name = text_input(inputs, "name")
    memory = state.memory()
    if not memory:
        raise BreakfastError("no breakfasts are taught yet: teach one first")
    items = None
    if name is not None:
        items = episodic.find(memory, name).items
    return state, name, items


def bring(settings: Settings, checked, view_for=None, detect_tap=None, announce=None, record=None) -> dict:
    """serve [NAME] [--sim]; ``view_for(items)``: the page's observer for the robot's run;
    ``announce(name, items, reason)``: told the STM's choice before the robot starts;
    ``record``: an MCAP file for the run (serve --sim --record)."""
    from breakfast_cli.planning.serving import serve_once

    state, name, _ = checked
    execute = sim_execute(settings, state, view_for, detect_tap, record) if settings.sim else None
    served = serve_once(state, name, settings.seed, execute=execute, announce=announce)
    return served_doc(served)


def sim_execute(settings: Settings, state, view_for, detect_tap, record=None):
    """serve --sim's executor, with the page's observer beside the robot (and a recorder, with ``record``)."""
    from breakfast_cli.recording.setup import setup_outcome
    from breakfast_cli.sessions.episode import run_setup

    detect = state.detector().detect
    if detect_tap is not None:
        detect = detect_tap(detect)
    seed = settings.seed or 0
    site = state.site()  # the store's site for its household

    def execute(items, steps):
        observers = [view_for(items)] if view_for is not None else []
        labels = {"items": ",".join(items), "seed": seed, **state.setup_options}
        return setup_outcome(lambda more: run_setup(items, seed=seed, catalog=state.catalog, scene=state.scene,
                                                    detect=detect, observers=[*observers, *more],
                                                    site=site, options=state.run_options), record, labels)

    return execute


def served_doc(served) -> dict:
    doc = served.to_json()
    doc["counts"] = served.counts
    return doc


# -- surprise -------------------------------------------------------------------------------
def surprise(settings: Settings, inputs: dict) -> dict:
    """surprise --explain: a new breakfast, why it is valid, remembered as pending."""
    from breakfast_cli.creativity import surprise as create
    from breakfast_cli.creativity.sampler import DEFAULT_JITTER
    from breakfast_cli.memory import surprises as feedback

    state = settings.state(sim=False)
    store = state.store
    if not state.memory():
        raise BreakfastError("no breakfasts are taught yet: teach some first")
    with store.locked():
        memory = state.memory()
        found = create(memory, state.catalog, seed=settings.seed, count=1, jitter=DEFAULT_JITTER,
                       rules_memory=feedback.rules_memory(memory, "taught"),
                       exclude=feedback.rejected_for(store, state.catalog))
        if not list(found):
            raise BreakfastError(found.note or "no new breakfast could be made from this memory")
        s = list(found)[0]
        feedback.propose(store, [(s.items, None)])
    return {**s.to_json(), "explain": explain_lines(s), "story": story(s, memory), "note": found.note}


def story(s, memory) -> list[dict]:
    """Why the surprise makes sense, as parts the page words from its string table: the taught
    breakfast it is closest to (what it adds to it and leaves out of it), then each food whose
    usual companions were added to it.  Only names of the user's own objects and breakfasts."""
    items = set(s.items)
    parts: list[dict] = []
    best, best_score = None, 0.0
    for b in memory:  # the closest by shared items over all items (Jaccard); the first of a tie
        theirs = set(b.items)
        score = len(items & theirs) / len(items | theirs)
        if score > best_score:
            best, best_score = b, score
    if best is not None:
        order = list(s.items) + [i for i in best.items if i not in items]
        parts.append({"kind": "like", "breakfast": best.name,
                      "added": [i for i in order if i in items and i not in best.items],
                      "dropped": [i for i in order if i in best.items and i not in items]})
    needs: dict[str, list[str]] = {}
    for a in s.added:
        needs.setdefault(a.for_, []).append(a.item)
    for food, added in needs.items():
        parts.append({"kind": "needs", "food": food, "added": added})
    if not needs:
        parts.append({"kind": "valid"})
    return parts


def explain_lines(s) -> list[str]:
    """surprise --explain's lines, for the page."""
    lines = [f"sampled from your breakfasts (thresholded at 0.5): {', '.join(s.sampled) or '(nothing)'}"]
    if not s.added:
        lines.append("valid as sampled: every food's requirements hold")
    for a in s.added:
        lines.append(f"added {a.item} for {a.for_}: {a.rule}")
    return lines


def check_surprise_bring(settings: Settings):
    from breakfast_cli.memory import surprises as feedback

    state = settings.state()
    pending = feedback.load(state.store).pending
    if not pending:
        raise BreakfastError("no surprise is pending: press Surprise me first")
    return state, pending[0].items


def surprise_bring(settings: Settings, checked, view_for=None, detect_tap=None, announce=None, record=None) -> dict:
    """surprise --sim for the pending surprise: set up, logged in STM, still awaiting an answer."""
    from breakfast_cli.memory import surprises as feedback
    from breakfast_cli.planning.serving import serve_items

    state, items = checked
    execute = sim_execute(settings, state, view_for, detect_tap, record) if settings.sim else None
    with state.store.locked():
        served = serve_items(state, "surprise", items, execute=execute, announce=announce)
        feedback.propose(state.store, [(tuple(items), served.day)])
    return served_doc(served)


def accept(settings: Settings, inputs: dict) -> dict:
    from breakfast_cli.memory import surprises as feedback

    state = settings.state(sim=False)
    b, day = feedback.accept(state.store, state.catalog, text_input(inputs, "name"))
    return {"name": b.name, "items": list(b.items), "origin": b.origin, "day": day}


def reject(settings: Settings, inputs: dict) -> dict:
    from breakfast_cli.memory import surprises as feedback

    state = settings.state(sim=False)
    items = feedback.reject(state.store, state.catalog)
    return {"items": list(items), "rejected": True}


def forget(settings: Settings, inputs: dict) -> dict:
    from breakfast_cli.memory import episodic

    state = settings.state(sim=False)
    name = text_input(inputs, "name", required=True)
    if inputs.get("confirm") is not True:
        raise BreakfastError(f"forgetting '{name}' needs confirming")
    gone = episodic.forget(state.store, state.catalog, name)
    return {"name": gone.name, "items": list(gone.items)}
