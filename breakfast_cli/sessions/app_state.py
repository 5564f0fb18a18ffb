"""The state one command (or one GUI request) works in: the store, the household it belongs to
(catalog, scene, perception model) loaded on first use, and how a --sim run sets up its robot.

The command line and the GUI build the same AppState, so both validate and lock one way.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path

from breakfast_cli.base.errors import BreakfastError
from breakfast_cli.base.limits import MAX_SEED

from breakfast_cli.sessions.run_options import ROBOTS, RunOptions  # noqa: F401  (ROBOTS: the commands' choices)

DEFAULT_SETUP = {"robot": "realistic", "recovery": True, "robot_seed": 0}


@dataclass
class AppState:
    """Global options, with the catalog, scene and store loaded on first use.

    ``bound``: the store's household (house/household.py) decides the catalog, scene and
    perception model unless an option says otherwise.  Commands that do not work on the
    user's store (``reproduce``: the paper's presets; ``simulate-days`` without --home or
    $BREAKFAST_HOME: a temporary store) use an unbound state: the options, else the shipped files."""

    home_option: Path | None = None  # --home as given (None: env var or platform dir)
    catalog_path: Path | None = None  # --catalog as given
    scene_path: Path | None = None  # --scene as given
    household_option: str | None = None  # --household NAME (a shipped scene), as given
    bound: bool = True
    model_dir_override: Path | None = None  # a temporary store running for a bound one uses its model
    durable: bool = True  # False for temporary stores: no fsync (memory/store.py)
    _cache: dict = field(default_factory=dict)
    # how --sim runs set up their robot, decided once (apply_sim_options)
    run_options: RunOptions = field(default_factory=RunOptions)

    @property
    def setup_options(self) -> dict:
        """The run options as JSON (a shard's setup_options, a recording's labels)."""
        return self.run_options.to_json()

    @property
    def home(self) -> Path:
        from breakfast_cli.memory.store import default_home

        return self.home_option if self.home_option is not None else default_home()

    @property
    def home_given(self) -> str | None:
        """Who chose the store: "--home", "$BREAKFAST_HOME" (it stands in for --home on every
        command), or None (the platform's data dir, which simulate-days does not use: it runs in a
        temporary store then)."""
        from breakfast_cli.memory.store import ENV_HOME

        if self.home_option is not None:
            return "--home"
        return f"${ENV_HOME}" if os.environ.get(ENV_HOME) else None

    @property
    def store(self):
        if "store" not in self._cache:
            from breakfast_cli.memory.store import Store

            store = Store(self.home, durable=self.durable)
            store.before_first_write = self._record_household
            self._cache["store"] = store
        return self._cache["store"]

    @property
    def record(self) -> dict | None:
        """The store's household record (None when unbound or not recorded yet)."""
        if not self.bound:
            return None
        if "record" not in self._cache:
            from breakfast_cli.house.household import read_record

            self._cache["record"] = read_record(self.store)
        return self._cache["record"]

    @property
    def catalog(self):
        if "catalog" not in self._cache:
            from breakfast_cli.house.household import load_catalog_for

            self._cache["catalog"] = load_catalog_for(self.store if self.bound else None, self.record, self.catalog_path)
        return self._cache["catalog"]

    @property
    def scene_choice(self):
        from breakfast_cli.house.household import resolve_scene_path

        return resolve_scene_path(self.store if self.bound else None, self.record, self.scene_path, self.household_option)

    @property
    def scene(self):
        if "scene" not in self._cache:
            from breakfast_cli.house.household import load_scene_for

            self._cache["scene"] = load_scene_for(self.scene_choice, self.catalog)
        return self._cache["scene"]

    def plan_house(self, site=None):
        """The house the commands plan in and check requests against (is every item on some
        table, do they fit the dining slots): the site's marked tables and what each holds, no
        positions (house/site.py); ``site`` when given (`serve --ros --site DIR`), else the
        store's.  Only a household that has no site (a scene file of your own, never imported
        with `breakfast site import`) is planned in its scene file; the world surveys it."""
        if site is not None:
            return site.mind_scene()
        if "plan_house" not in self._cache:
            stored = self._store_site()
            if stored is None:
                self._cache["plan_house"] = self.scene
            else:
                from breakfast_cli.house.household import check_fits

                house = stored.mind_scene()
                check_fits(self.scene_choice, house.objects, self.catalog)  # as the scene's check says it
                self._cache["plan_house"] = house
        return self._cache["plan_house"]

    def _store_site(self):
        if "plan_site" not in self._cache:
            self._cache["plan_site"] = self.site()
        return self._cache["plan_site"]

    def world_household(self):
        """(scene, scene_path) to hand a run whose world is built in its driver process: with a
        site, (None, the scene file's path), which only the world's process reads; a household
        without one, (the Scene, None), planned in here as well."""
        return (None, self.scene_choice.path) if self._store_site() is not None else (self.scene, None)

    @property
    def household(self) -> str:
        """The household's label ('tidy', 'cluttered' or the scene file's path), read off the
        resolved scene's path: no scene file is loaded for it."""
        from breakfast_cli.house.resources import household_label

        return household_label(self.scene_choice.path)

    @property
    def model_dir(self) -> Path | None:
        """The perception model to use: the store's own when it has one (None: the shipped model)."""
        if self.model_dir_override is not None or not self.bound:
            return self.model_dir_override
        from breakfast_cli.house.household import model_dir_of

        return model_dir_of(self.store)

    def site(self, site_dir: Path | None = None, required: bool = False):
        """What the robot's mind starts with (breakfast_cli.house.site): ``site_dir`` when given
        (an owner's own: `serve --ros --site DIR`); else the store's site for its household,
        ``<store>/sites/<household>/`` (copied there from the shipped one when the store records
        its household, on its first write; `breakfast site import DIR` puts an owner's own there);
        else the shipped one (sim_scenes/sites/<household>/: a store from before sites, or a
        run without a store); else None (a --sim run's world then surveys the household) or,
        when ``required``, a one-line error."""
        return self.site_choice(site_dir, required)[0]

    def site_choice(self, site_dir: Path | None = None, required: bool = False):
        """(the Site or None, where it came from: "--site", "store", "shipped" or None, its directory)."""
        from breakfast_cli.house.resources import household_label
        from breakfast_cli.house.site import load_site, shipped_site_dir

        if site_dir is not None:
            return load_site(Path(site_dir)), "--site", Path(site_dir)
        label = household_label(self.scene_choice.path)
        if self.bound:
            stored = self.store_site_dir()
            if (stored / "map.yaml").is_file():
                return load_site(stored), "store", stored
        shipped = shipped_site_dir(self.scene_choice.path)
        if (shipped / "map.yaml").is_file():
            return load_site(shipped), "shipped", shipped
        if required:
            raise BreakfastError(f"no site for the household '{label}': give the robot's map and marked tables "
                                 "with --site DIR, or `breakfast site import DIR` (sim_scenes/sites/README.md)")
        return None, None, None

    def store_site_dir(self) -> Path:
        """Where the store keeps its household's site: <store>/sites/<household>/."""
        from breakfast_cli.house.resources import household_label
        from breakfast_cli.house.site import SITES_SUBDIR

        label = household_label(self.scene_choice.path)
        return self.store.path(SITES_SUBDIR) / Path(label).name.removesuffix(".yaml")

    def train_hint(self) -> str:
        return f"train one for this household with `breakfast --home {self.home} perception train`"

    def detector(self, spec: str | None = None, label_map: str | None = None):
        """The detector a --sim command or perception teaching uses (the store's model when there is one)."""
        from breakfast_cli.perception.detector import load_detector

        return load_detector(spec, self.catalog, self.model_dir, retrain=self.train_hint(), label_map=label_map)

    def memory(self):
        """The taught breakfasts (validated)."""
        from breakfast_cli.memory import episodic

        try:
            return episodic.load(self.store, self.catalog)
        except BreakfastError as exc:
            if "unknown object" in str(exc) and self.bound and self.record is None:
                raise BreakfastError(f"{exc} (was this store taught with --catalog FILE? pass it again)") from None
            raise

    def _record_household(self, store) -> None:
        """Before a store's first write: remember its catalog and scene (house/household.py)."""
        from breakfast_cli.house.household import FILE, make_record, resolve_catalog_path, write_record
        from breakfast_cli.memory import episodic

        if store.path(FILE).exists():
            return
        catalog = self.catalog
        scene_choice = self.scene_choice
        if scene_choice.explicit:  # a household given for this store must fit its catalog: its site's
            self.plan_house()  # marks when it has one (the scene file is the world's), else its scene
        if store.path(episodic.FILE).exists():  # a store from before records: only a catalog that reads it
            try:
                episodic.load(store, catalog)
            except BreakfastError:
                return
        catalog_choice = resolve_catalog_path(store if self.bound else None, self.record, self.catalog_path)
        record, copies = make_record(catalog_choice, scene_choice)
        copied = self._copy_shipped_site(store)
        try:
            write_record(store, record, copies)
        except BaseException:
            self._forget_copied_site(store, copied)
            raise
        self._cache["record"] = record

    def _copy_shipped_site(self, store) -> Path | None:
        """A new store's site: the household's shipped one, copied as it is (inside the lock,
        before the record that says the store belongs to the household); the directory it made."""
        from breakfast_cli.house.site import read_site_files, shipped_site_dir, write_site_files

        shipped = shipped_site_dir(self.scene_choice.path)
        stored = self.store_site_dir()
        if not (shipped / "map.yaml").is_file() or (stored / "map.yaml").exists():
            return None
        try:
            write_site_files(read_site_files(shipped), stored, durable=store.durable)
        except BaseException:
            self._forget_copied_site(store, stored)
            raise
        return stored

    @staticmethod
    def _forget_copied_site(store, stored: Path | None) -> None:
        """Take away a site copied for a first write that then failed (a full disk): the store is
        left as it was, and a new home can be removed again."""
        import contextlib
        import shutil

        if stored is None:
            return
        shutil.rmtree(stored, ignore_errors=True)
        with contextlib.suppress(OSError):
            stored.parent.rmdir()  # <store>/sites/, if nothing else is in it

    def remember_household(self) -> None:
        """Record the household now (a command that writes into the store other than through it)."""
        with self.store.locked():
            self._record_household(self.store)

    def detached(self) -> "AppState":
        """The same options, not bound to the store's household."""
        return AppState(self.home_option, self.catalog_path, self.scene_path, self.household_option, bound=False,
                        run_options=self.run_options)

    def with_home(self, home: Path) -> "AppState":
        """The same household and robot options over another store (e.g. a temporary one)."""
        return AppState(home, Path(self.catalog.source), self.scene_choice.path, None, bound=False,
                        model_dir_override=self.model_dir, durable=False,
                        _cache={k: v for k, v in self._cache.items() if k in ("catalog", "scene")},
                        run_options=self.run_options)


def check_robot_seed(value) -> int:
    """--robot-seed: a seed like any other (MAX_SEED), in the words its tests know."""
    if isinstance(value, bool) or not isinstance(value, int) or not 0 <= value <= MAX_SEED:
        raise BreakfastError(f"--robot-seed must be an integer from 0 to {MAX_SEED} (got {value})")
    return value


def apply_sim_options(state: AppState, robot: str, household: str | None, recovery: bool, robot_seed: int,
                      sim: bool = True) -> None:
    """Check the robot options and put them (and the household's scene) on the state; for a
    run of the realistic robot (`sim`), the store's camera calibration too (calibration_file)."""
    from breakfast_cli.house.household import resolve_scene_path

    if robot not in ROBOTS:
        raise BreakfastError(f"unknown robot '{robot}' (choices: realistic, ideal)")
    if household is not None:
        resolve_scene_path(None, None, state.scene_path, household)  # the one place --household is checked
        state.household_option = household
        state._cache.pop("scene", None)
        state._cache.pop("plan_house", None)
        state._cache.pop("plan_site", None)
    check_robot_seed(robot_seed)
    correction = None
    if sim and robot == "realistic":
        from breakfast_cli.memory.calibration_file import load_correction

        correction = load_correction(state.store, int(robot_seed))
    state.run_options = RunOptions(robot, bool(recovery), int(robot_seed), correction)
