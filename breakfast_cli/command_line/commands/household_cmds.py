"""household show | update: which catalog, scene and perception model a store belongs to."""

from __future__ import annotations

import typer

from breakfast_cli.base.errors import BreakfastError
from breakfast_cli.command_line.support import command, emit_json, get_state

household_app = typer.Typer(help="The catalog, scene and perception model this store belongs to.",
                            rich_markup_mode=None, no_args_is_help=True)


def _describe(state) -> dict:
    choice = state.scene_choice
    record = state.record
    return {
        "home": str(state.home),
        "recorded": record is not None,
        "catalog": {"file": state.catalog.source, "objects": len(state.catalog),
                    **({"recorded_from": record["catalog"]["path"]} if record and record.get("catalog") else {})},
        "scene": {"file": str(choice.path), "chosen_by": choice.how,
                  **({"recorded_from": record["scene"]["path"]} if record and record.get("scene") else {})},
        "perception_model": str(state.model_dir) if state.model_dir else "shipped (data/perception/)",
    }


def register(app: typer.Typer, reproduce_app: typer.Typer) -> None:
    @command(household_app, "show")
    def show(ctx: typer.Context, json_out: bool = typer.Option(False, "--json", help="Print JSON.")) -> None:
        """Show the store's catalog, scene and perception model, and where each came from."""
        doc = _describe(get_state(ctx))
        if json_out:
            emit_json(doc)
            return
        typer.echo(f"home: {doc['home']}" + ("" if doc["recorded"] else " (no household recorded yet)"))
        typer.echo(f"catalog: {doc['catalog']['file']} ({doc['catalog']['objects']} objects)")
        typer.echo(f"scene: {doc['scene']['file']} (chosen by {doc['scene']['chosen_by']})")
        typer.echo(f"perception model: {doc['perception_model']}")

    @command(household_app, "update")
    def update(ctx: typer.Context, json_out: bool = typer.Option(False, "--json", help="Print JSON.")) -> None:
        """Record the global --catalog / --scene as this store's household (the memory must read under it)."""
        from breakfast_cli.house.catalog import load_catalog
        from breakfast_cli.house.household import load_scene_for, make_record, resolve_catalog_path, write_record
        from breakfast_cli.memory import episodic

        state = get_state(ctx)
        store = state.store
        with store.locked():
            record = state.record
            catalog_choice = resolve_catalog_path(store, record, state.catalog_path)
            catalog = load_catalog(catalog_choice.path)  # the new one: no mismatch check here
            try:
                episodic.load(store, catalog)
            except BreakfastError as exc:
                raise BreakfastError(f"the taught breakfasts do not read under {catalog_choice.path}: {exc}") from None
            scene_choice = state.scene_choice
            if scene_choice.explicit or scene_choice.how == "store":
                load_scene_for(scene_choice, catalog)
            new, copies = make_record(catalog_choice, scene_choice)
            store.before_first_write = None
            write_record(store, new, copies)
        state._cache.clear()
        state.catalog_path = state.scene_path = None
        doc = _describe(state)
        if json_out:
            emit_json(doc)
        else:
            typer.echo(f"{doc['home']} now belongs to {doc['catalog']['file']} and {doc['scene']['file']}")

    app.add_typer(household_app, name="household")
