"""teach, memory list|show|forget|export, eat, stm show|clear."""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer

from breakfast_cli.base.errors import BreakfastError
from breakfast_cli.base.text import plural
from breakfast_cli.command_line.commands.perception_cmds import LABEL_MAP_HELP
from breakfast_cli.command_line.completion import breakfast_names
from breakfast_cli.command_line.support import command, console, emit_json, get_state, split_items, titled_table

memory_app = typer.Typer(help="List, show, forget and export taught breakfasts.", rich_markup_mode=None, no_args_is_help=True)
stm_app = typer.Typer(help="The short-term memory: what was eaten on recent days.", rich_markup_mode=None, no_args_is_help=True)


def _items_table(title: str, breakfasts):
    table = titled_table(title)  # "N breakfasts in HOME": never split mid-path when the terminal is wide enough
    table.add_column("breakfast", style="bold")
    table.add_column("items")
    table.add_column("taught from", style="dim")  # one column: an accepted surprise is 'surprise', once
    for b in breakfasts:
        table.add_row(b.name, ", ".join(b.items), taught_from(b))
    return table


def taught_from(b) -> str:
    """How a breakfast came to be known: its source (items, preset, sim, image), or 'surprise'
    for an accepted surprise (whose source says the same, or how a re-taught export arrived)."""
    return "surprise" if b.origin == "surprise" else b.source


def _seen_breakfast(state, name, sim_place, image, depth, camera, detector, seed, label_map=None):
    """The breakfast as the robot's perception saw it (--sim-place or --image), and the JSON to print."""
    from breakfast_cli.memory import episodic
    from breakfast_cli.perception import teaching

    episodic.check_name(name)
    if sim_place is not None:
        placed = teaching.check_placement(split_items(sim_place), state.scene, state.catalog)
        from breakfast_cli.memory.calibration_file import load_correction
        from breakfast_cli.sessions.teaching import see_sim_placement

        det = state.detector(detector, label_map)
        # the realistic robot 0 (as `serve --sim`'s default), with its stored calibration if any
        result = see_sim_placement(state.scene, state.catalog, placed, seed, det,
                                   camera_correction=load_correction(state.store, 0), site=state.site())
        seen = result.seen
        doc = {"name": name, "placed": result.placed, "seen": seen, "learning_error": result.learning_error}
        note = (f"learning error: placed {', '.join(result.placed)}; missed {', '.join(result.missed) or 'nothing'}, "
                f"saw extra {', '.join(result.extra) or 'nothing'}") if result.learning_error else None
    else:
        det = state.detector(detector, label_map)
        seen, _ = teaching.see_image(image, depth, state.scene, state.catalog, det, camera)
        doc, note = {"name": name, "image": str(image), "seen": seen}, None
    if not seen:
        raise BreakfastError("perception saw no catalog object: nothing taught")
    return episodic.make_breakfast(name, seen, state.catalog, source="sim" if sim_place else "image"), doc, note


def register(app: typer.Typer, reproduce_app: typer.Typer) -> None:
    @command(app, "teach")
    def teach(
        ctx: typer.Context,
        name: Optional[str] = typer.Argument(None, help="Name of the breakfast option."),
        items: Optional[str] = typer.Option(None, "--items", help="Comma-separated objects, e.g. milk,cup."),
        from_file: Optional[str] = typer.Option(
            None, "--from-file", help="Teach every breakfast of a preset (paper-7, large-20, unconventional-12) or YAML file."
        ),
        replace: bool = typer.Option(False, "--replace", help="Overwrite breakfasts that are already taught."),
        sim_place: Optional[str] = typer.Option(
            None, "--sim-place", help="Place these objects on the simulated dining table; teach what the robot sees."
        ),
        image: Optional[Path] = typer.Option(None, "--image", help="Teach what perception sees in an RGB image file."),
        depth: Optional[Path] = typer.Option(None, "--depth", help="Depth for --image: 16-bit PNG (mm) or .npy (m)."),
        camera: Optional[Path] = typer.Option(
            None, "--camera", help="Camera of --image: a detections.json from `breakfast capture` (default: the teach pose)."
        ),
        detector: Optional[str] = typer.Option(
            None, "--detector", help="builtin (default), darknet:CFG,WEIGHTS,NAMES or onnx:MODEL,NAMES[,SIZE]."
        ),
        label_map: Optional[str] = typer.Option(None, "--label-map", help=LABEL_MAP_HELP),
        seed: int = typer.Option(0, "--seed", help="Seed of the simulated placement, lighting and sensor noise."),
        json_out: bool = typer.Option(False, "--json", help="Print JSON."),
    ) -> None:
        """Teach a breakfast option (stored in episodic memory)."""
        from breakfast_cli.house.resources import preset_path
        from breakfast_cli.memory import episodic

        state = get_state(ctx)
        given = [o for o, v in (("--items", items), ("--from-file", from_file), ("--sim-place", sim_place),
                                ("--image", image)) if v is not None]
        if len(given) > 1:
            raise BreakfastError(f"give one of --items, --from-file, --sim-place, --image, not both ({' and '.join(given)})")
        if label_map is not None and sim_place is None and image is None:
            raise BreakfastError("--label-map goes with --image or --sim-place (and a darknet/onnx --detector)")
        if (depth is not None or camera is not None) and image is None:
            raise BreakfastError("--depth and --camera go with --image")
        seen_doc = le_note = None
        if from_file is not None:
            if name is not None:
                raise BreakfastError("give either NAME --items ... or --from-file, not both")
            new = episodic.load_preset(preset_path(from_file), state.catalog)
        elif name is None or not given:
            raise BreakfastError("teach needs NAME and --items a,b,c, --sim-place a,b,c or --image RGB (or --from-file PRESET)")
        elif sim_place is not None or image is not None:
            seen_breakfast, seen_doc, le_note = _seen_breakfast(state, name, sim_place, image, depth, camera, detector, seed,
                                                                 label_map)
            new = [seen_breakfast]
        else:
            new = [episodic.make_breakfast(name, split_items(items), state.catalog)]
        episodic.teach(state.store, state.catalog, new, replace=replace)
        if seen_doc is not None:
            if json_out:
                emit_json(seen_doc)
            else:
                typer.echo(f"taught '{name}': {', '.join(new[0].items)} (what the robot saw)")
                if le_note:
                    typer.echo(le_note)
        elif json_out:
            emit_json(new[0].to_json() if from_file is None else [b.to_json() for b in new])
        elif from_file is None:
            typer.echo(f"taught '{new[0].name}': {', '.join(new[0].items)}")
        else:
            console().print(_items_table(f"taught {plural(len(new), 'breakfast')} into {state.home}", new))

    @command(memory_app, "list")
    def memory_list(ctx: typer.Context, json_out: bool = typer.Option(False, "--json", help="Print JSON.")) -> None:
        """List the taught breakfasts."""
        state = get_state(ctx)
        memory = state.memory()
        if json_out:
            emit_json([{**b.to_json(), "origin": b.origin} for b in memory])
        elif not memory:
            typer.echo(f"no breakfasts taught yet in {state.home} (try `breakfast teach --from-file paper-7`)")
        else:
            console().print(_items_table(f"{plural(len(memory), 'breakfast')} in {state.home}", memory))

    @command(memory_app, "show")
    def memory_show(
        ctx: typer.Context,
        name: str = typer.Argument(..., help="Breakfast name.", autocompletion=breakfast_names),
        json_out: bool = typer.Option(False, "--json", help="Print JSON."),
    ) -> None:
        """Show one breakfast with its object LV and food-context LV."""
        from breakfast_cli.memory import episodic
        from breakfast_cli.memory.encoding import encode, food_context

        state = get_state(ctx)
        b = episodic.find(state.memory(), name)
        lv = encode(b.items, state.catalog)
        ctx_lv = food_context(lv, state.catalog)
        doc = {
            **b.to_json(),
            "source": b.source,
            "taught_at": b.taught_at,
            "origin": b.origin,
            "object_lv": [int(v) for v in lv],
            "food_context_lv": {"food": [int(v) for v in ctx_lv.food], "utensil": [int(v) for v in ctx_lv.utensil]},
        }
        if json_out:
            emit_json(doc)
            return
        bits = lambda v: "".join(str(int(x)) for x in v)  # noqa: E731
        typer.echo(f"{b.name}: {', '.join(b.items)}")
        typer.echo(f"  source: {b.source}   origin: {b.origin}   taught: {b.taught_at or '-'}")
        typer.echo(f"  object LV       {bits(lv)}")
        typer.echo(f"  food-context LV food {bits(ctx_lv.food)} | utensil {bits(ctx_lv.utensil)}")
        import textwrap  # the dimensions' names, wrapped to 80 columns

        typer.echo(textwrap.fill(", ".join(state.catalog.names), 80, initial_indent="  dims: ", subsequent_indent="        "))

    @command(memory_app, "forget")
    def memory_forget(
        ctx: typer.Context,
        name: str = typer.Argument(..., help="Breakfast name.", autocompletion=breakfast_names),
        json_out: bool = typer.Option(False, "--json", help="Print JSON."),
    ) -> None:
        """Forget a taught breakfast."""
        from breakfast_cli.memory import episodic

        state = get_state(ctx)
        gone = episodic.forget(state.store, state.catalog, name)
        if json_out:
            emit_json(gone.to_json())
        else:
            typer.echo(f"forgot '{gone.name}' ({', '.join(gone.items)})")

    @command(memory_app, "export", outputs={"out": "file"})
    def memory_export(
        ctx: typer.Context,
        out: Optional[Path] = typer.Option(None, "--out", help="Write to this file instead of stdout."),
        json_out: bool = typer.Option(False, "--json", help="JSON instead of YAML (teach --from-file reads both); "
                                      "with --out, print {\"out\", \"breakfasts\"}."),
    ) -> None:
        """Export memory as a preset file that `teach --from-file` reads back."""
        import json

        from breakfast_cli.base.yamlio import SCHEMA_VERSION, dump_yaml

        state = get_state(ctx)
        # an accepted surprise keeps its origin through export and `teach --from-file`
        entries = [{**b.to_json(), **({"origin": b.origin} if b.origin != "taught" else {})} for b in state.memory()]
        doc = {"schema_version": SCHEMA_VERSION, "breakfasts": entries}
        text = json.dumps(doc, indent=2) + "\n" if json_out else dump_yaml(doc)
        if out is None:
            typer.echo(text, nl=False)
            return
        from breakfast_cli.base.outputs import write_file

        write_file(out, text)  # atomic: a full disk leaves the old file, never a truncated one
        if json_out:
            emit_json({"out": str(out), "breakfasts": len(doc["breakfasts"])})
        else:
            typer.echo(f"exported {plural(len(doc['breakfasts']), 'breakfast')} to {out}")

    @command(app, "eat")
    def eat(
        ctx: typer.Context,
        name: str = typer.Argument(..., help="The taught breakfast the user ate.", autocompletion=breakfast_names),
        stm_days: Optional[int] = typer.Option(None, "--stm-days", help="Set the STM window k (days)."),
        json_out: bool = typer.Option(False, "--json", help="Print JSON."),
    ) -> None:
        """Log a breakfast the user ate without the robot (the next day in STM)."""
        from breakfast_cli.memory import episodic, stm

        state = get_state(ctx)
        if stm_days is not None:
            stm.check_k(stm_days)
        with state.store.locked():
            b = episodic.find(state.memory(), name)
            day = stm.log_day(state.store, b.name, b.items, "eaten", stm_days)
        if json_out:
            emit_json(day.to_json())
        else:
            typer.echo(f"day {day.day}: ate '{b.name}'")

    @command(stm_app, "show")
    def stm_show(ctx: typer.Context, json_out: bool = typer.Option(False, "--json", help="Print JSON.")) -> None:
        """Show the last k days and how often each option was eaten in them."""
        from breakfast_cli.memory import stm

        state = get_state(ctx)
        short = stm.load(state.store)
        counts = short.counts([b.name for b in state.memory()])
        low = min(counts.values()) if counts else 0
        doc = {
            "k": short.k,
            "next_day": short.next_day,
            "window": [d.to_json() for d in short.window()],
            "counts": counts,
            "least_eaten": sorted(n for n, c in counts.items() if c == low),
        }
        if json_out:
            emit_json(doc)
            return
        out = console()
        days = titled_table(f"short-term memory: last {plural(short.k, 'day')} (next is day {short.next_day})")
        for col in ("day", "breakfast", "how"):
            days.add_column(col)
        for d in short.window():
            days.add_row(str(d.day), d.breakfast, d.reason)
        out.print(days)
        eaten = titled_table("times eaten in the window")
        eaten.add_column("breakfast")
        eaten.add_column("eaten", justify="right")
        for n, c in counts.items():
            eaten.add_row(n + (" *" if c == low else ""), str(c))
        out.print(eaten)
        if counts:
            out.print("* least eaten: `breakfast serve` picks one of these")

    @command(stm_app, "clear")
    def stm_clear(ctx: typer.Context, json_out: bool = typer.Option(False, "--json", help="Print JSON.")) -> None:
        """Forget the day log (keeps k and the taught breakfasts)."""
        from breakfast_cli.memory import stm

        state = get_state(ctx)
        with state.store.locked():
            short = stm.load(state.store)
            stm.save(state.store, stm.ShortTermMemory(short.k, []))
        if json_out:
            emit_json({"cleared_days": len(short.days), "k": short.k})
        else:
            typer.echo(f"cleared the day log ({plural(len(short.days), 'day')})")

    app.add_typer(memory_app, name="memory")
    app.add_typer(stm_app, name="stm")
