"""site show | import: the map and marked tables the robot's mind starts with, kept per household."""

from __future__ import annotations

from pathlib import Path

import typer

from breakfast_cli.command_line.support import command, emit_json, get_state

site_app = typer.Typer(help="The robot's site: its map (map_server's PGM + YAML) and the tables marked on it.",
                       rich_markup_mode=None, no_args_is_help=True)


def _describe(state) -> dict:
    from breakfast_cli.house.resources import household_label

    site, how, where = state.site_choice(required=True)
    occ, _, res = site.occupancy()
    return {"home": str(state.home), "household": household_label(state.scene_choice.path),
            "site": str(where), "from": how, "store_site": str(state.store_site_dir()),
            "map": {"source": site.map_source, "resolution_m": site.resolution,
                    "cells": [int(occ.shape[0]), int(occ.shape[1])], "origin": list(site.origin)},
            "tables": [{"name": t.name, "role": t.role, "slots": len(t.slots), "holds": list(t.holds)}
                       for t in site.tables.values()],
            "marking_error": site.marking_error}


def register(app: typer.Typer, reproduce_app: typer.Typer) -> None:
    @command(site_app, "show")
    def show(ctx: typer.Context, json_out: bool = typer.Option(False, "--json", help="Print JSON.")) -> None:
        """Show the site the robot uses for this store's household and where it comes from
        (the store's own, <store>/sites/<household>/, copied from the shipped one when the store
        was made; or the shipped one, for a store from before sites)."""
        doc = _describe(get_state(ctx))
        if json_out:
            emit_json(doc)
            return
        m = doc["map"]
        typer.echo(f"site: {doc['site']} ({doc['from']}) for the household {doc['household']}")
        typer.echo(f"map: {m['source']}, {m['cells'][0]} x {m['cells'][1]} cells of {m['resolution_m']} m")
        for t in doc["tables"]:
            typer.echo(f"  {t['name']} ({t['role']}): {t['slots']} slots, holds {', '.join(t['holds']) or 'nothing'}")

    @command(site_app, "import")
    def import_cmd(ctx: typer.Context,
                   directory: Path = typer.Argument(..., help="A site directory: map.yaml, its PGM, tables.yaml."),
                   json_out: bool = typer.Option(False, "--json", help="Print JSON.")) -> None:
        """Make an owner's own site (a gmapping map and the tables marked on it) this store's
        site for its household; it is checked whole first, and the store keeps a copy."""
        from breakfast_cli.house.site import read_site_files, write_site_files

        state = get_state(ctx)
        files = read_site_files(directory)  # a bad site is one line, and the store is left as it was
        store = state.store
        with store.locked():
            state.remember_household()
            write_site_files(files, state.store_site_dir(), durable=store.durable)
        doc = _describe(state)
        if json_out:
            emit_json(doc)
        else:
            typer.echo(f"{doc['site']} is now the site of {doc['household']} in {doc['home']}")

    app.add_typer(site_app, name="site")
