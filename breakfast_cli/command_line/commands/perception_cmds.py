"""perception train | eval, and capture: the robot's eyes on the command line."""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer

from breakfast_cli.base.errors import BreakfastError
from breakfast_cli.base.progress import progress_bar
from breakfast_cli.base.text import plural
from breakfast_cli.command_line.completion import EXPORT_FORMATS, choices, households
from breakfast_cli.command_line.support import command, console, emit_json, get_state

perception_app = typer.Typer(help="Train and evaluate the object detector on synthetic RGB-D captures.",
                             rich_markup_mode=None, no_args_is_help=True)

DETECTOR_HELP = "builtin (default), darknet:CFG,WEIGHTS,NAMES or onnx:MODEL,NAMES[,SIZE]."
LABEL_MAP_HELP = ("With a darknet/onnx --detector trained on other classes: coco (COCO's cup, bowl, spoon, knife, "
                  "fork, banana, apple, orange) or a YAML file of detector class: catalog name; other classes are dropped.")


def eval_household(state, household: str | None):
    """(name for the JSON, scene, protocol) of `perception eval --household`: tidy is judged on
    random arrangements on its tables, cluttered as it stands; --scene FILE on arrangements."""
    from breakfast_cli.house.household import household_scene_path
    from breakfast_cli.house.scene import load_scene

    if household is None:
        if state.scene_path is not None:
            return str(state.scene_path), state.scene, "arrangements"
        household = "tidy"
    path = household_scene_path(household)  # a one-line error listing the choices
    if state.scene_path is not None:
        raise BreakfastError("--household and --scene both name a household: give one of them")
    return household, load_scene(path, state.catalog), "household" if household == "cluttered" else "arrangements"


def eval_table(report: dict):
    from rich.table import Table

    where = report.get("household", "tidy")
    how = "as it stands" if report.get("protocol") == "household" else "random arrangements"
    dress = report.get("appearances", "catalog")
    dress = "" if dress == "catalog" else f", objects in held-out appearances ({dress})"
    t = Table(title=f"perception eval, {where} household ({how}{dress}): {report['images']} held-out captures "
                    f"(odd seeds)")
    t.add_column("object", style="bold")
    t.add_column("precision", justify="right")
    t.add_column("recall", justify="right")
    t.add_column("support", justify="right")
    for name, row in report["classes"].items():
        style = "" if row["precision"] >= 0.95 and row["recall"] >= 0.95 else "red"
        t.add_row(name, f"{row['precision']:.3f}", f"{row['recall']:.3f}", str(row["support"]), style=style)
    return t


def confusion_table(report: dict):
    """Rows: what stood there (a catalog object, or unknown: no catalog object); beside it what
    the detector said at its place, most often first."""
    from rich.table import Table

    t = Table(title="confusion: what stood there, and what was detected at its place")
    t.add_column("true", style="bold")
    t.add_column("detected as")
    for name, row in report["confusion"].items():
        said = sorted(row.items(), key=lambda kv: (-kv[1], kv[0]))
        t.add_row(name, ", ".join(f"{k} {v}" for k, v in said),
                  style="" if said and said[0][0] == name else "red")
    return t


def register(app: typer.Typer, reproduce_app: typer.Typer) -> None:
    @command(perception_app, "train", outputs={"model_dir": "dir"})
    def train_cmd(
        ctx: typer.Context,
        images: int = typer.Option(400, "--images", help="Synthetic captures to render (even seeds)."),
        seed: int = typer.Option(0, "--seed", help="Base seed of the training set."),
        model_dir: Optional[Path] = typer.Option(
            None, "--model-dir", help="Where to save (default: the store's perception/; never the shipped data/perception/)."),
        json_out: bool = typer.Option(False, "--json", help="Print JSON."),
    ) -> None:
        """Render a synthetic training set of this household's objects, train the detector, save it
        into the store (the --sim commands then use it)."""
        from breakfast_cli.house.household import store_model_dir
        from breakfast_cli.perception.detector import MODEL_DIR
        from breakfast_cli.synthetic.train import train
        from breakfast_cli.world.world import open_world

        state = get_state(ctx)
        target = model_dir or store_model_dir(state.store)
        if target.absolute().resolve() == MODEL_DIR.resolve():
            raise BreakfastError(f"{MODEL_DIR} holds the shipped model: train into the store (the default) "
                                 "or another --model-dir")
        if model_dir is None:
            state.remember_household()  # the model belongs to this store's catalog
        with open_world(state.scene, state.catalog, seed=seed, settle=0) as world, \
                progress_bar(images, "rendering and training", json_out) as tick:
            summary = train(world, images, seed, progress=tick, model_dir=target)
        summary.pop("detector")
        summary["seconds"] = round(summary["seconds"], 1)
        if json_out:
            emit_json(summary)
        else:
            typer.echo(f"trained on {summary['segments']} segments from {images} captures "
                       f"({summary['classes']} classes) in {summary['seconds']} s; saved to {target}")

    @command(perception_app, "eval")
    def eval_cmd(
        ctx: typer.Context,
        images: int = typer.Option(200, "--images", help="Held-out captures to render (odd seeds)."),
        seed: int = typer.Option(0, "--seed", help="Base seed of the test set."),
        model_dir: Optional[Path] = typer.Option(
            None, "--model-dir", help="Model to evaluate (default: the store's, else the shipped data/perception/)."),
        household: Optional[str] = typer.Option(
            None, "--household", help="tidy (default; random arrangements on its tables) or cluttered (as it stands).",
            autocompletion=households),
        lookalikes: Optional[str] = typer.Option(
            None, "--lookalikes", help="With the tidy household's arrangements: 1-3 generated non-catalog look-alikes "
                                       "among the objects, of appearances held out from training (held-out) or of "
                                       "the training half (training)."),
        appearances: Optional[str] = typer.Option(
            None, "--appearances", help="With the tidy household's arrangements: the catalog objects in appearances "
                                        "never used in training: batch (their own print, colours shifted) or brand "
                                        "(another brand's print from held-out hues and patterns)."),
        json_out: bool = typer.Option(False, "--json", help="Print JSON."),
    ) -> None:
        """Per-class precision/recall, the confusion matrix (with unknown) and 3D position error on
        held-out synthetic captures."""
        from breakfast_cli.perception.detector import load_builtin
        from breakfast_cli.synthetic.train import evaluate
        from breakfast_cli.world.world import open_world

        state = get_state(ctx)
        if lookalikes not in (None, "held-out", "training"):
            raise BreakfastError(f"unknown --lookalikes '{lookalikes}': use held-out or training")
        if appearances not in (None, "batch", "brand"):
            raise BreakfastError(f"unknown --appearances '{appearances}': use batch or brand")
        name, scene, protocol = eval_household(state, household)
        if appearances is not None and protocol != "arrangements":
            raise BreakfastError("--appearances goes with the tidy household's random arrangements, not --household cluttered")
        if lookalikes is not None and protocol != "arrangements":
            raise BreakfastError("--lookalikes goes with the tidy household's random arrangements, not --household cluttered")
        hint = f"train one with `breakfast perception train --model-dir {model_dir}`" if model_dir else state.train_hint()
        detector = load_builtin(model_dir or state.model_dir, state.catalog, hint)
        with open_world(scene, state.catalog, seed=seed, settle=0) as world, \
                progress_bar(images, "evaluating", json_out) as tick:
            report = evaluate(world, detector, images, seed, progress=tick, protocol=protocol,
                              lookalikes=None if lookalikes is None else lookalikes.replace("-", "_"),
                              appearances=appearances)
        report["household"] = name
        if json_out:
            emit_json(report)
            return
        con = console()
        con.print(eval_table(report))
        pe = report["position_error_m"]
        con.print(f"3D position error: median {pe['median'] * 100:.2f} cm, p95 {pe['p95'] * 100:.2f} cm; "
                  f"detection+lifting {report['ms_per_frame']:.1f} ms/frame "
                  f"(render {report['render_ms_per_frame']:.1f} ms); "
                  f"{report['not_scored']['hidden_or_truncated']} objects hidden or cut by the frame not scored")
        con.print(confusion_table(report))
        dis = report["distractors"]
        if dis["seen"]:
            taken = ", ".join(f"{k} {v}" for k, v in dis["as"].items()) or "none"
            con.print(f"distractors in view: {dis['seen']}; taken for catalog objects: {dis['taken_for_objects']} "
                      f"({taken})")

    @command(perception_app, "export", outputs={"out": "dir"})
    def export_cmd(
        ctx: typer.Context,
        images: int = typer.Option(..., "--images", help="Synthetic captures to render (training seeds: even)."),
        fmt: str = typer.Option(..., "--format", help="yolo (images/, labels/, data.yaml, obj.names) or coco (instances.json).",
                                autocompletion=choices(EXPORT_FORMATS)),
        out: Path = typer.Option(..., "--out", help="A new or empty directory for the dataset."),
        household: Optional[str] = typer.Option(
            None, "--household", help="tidy (default; random arrangements as `perception train` renders them) or "
                                      "cluttered (the household as it stands, distractors unlabelled).",
            autocompletion=households),
        seed: int = typer.Option(0, "--seed", help="Base seed of the images (same seed, same files)."),
        json_out: bool = typer.Option(False, "--json", help="Print JSON."),
    ) -> None:
        """Write synthetic RGB-D captures with their boxes as a YOLO or COCO dataset, with depth and cameras."""
        from breakfast_cli.synthetic.export import check_export_dir, check_format, export_dataset
        from breakfast_cli.world.world import open_world

        state = get_state(ctx)
        check_format(fmt)
        check_export_dir(out)
        name, scene, protocol = eval_household(state, household)
        with open_world(scene, state.catalog, seed=seed, settle=0) as world, \
                progress_bar(images, f"exporting ({fmt})", json_out) as tick:
            summary = export_dataset(world, images, fmt, out, seed, protocol, name, progress=tick)
        if json_out:
            emit_json(summary)
        else:
            typer.echo(f"wrote {plural(images, 'image')} with {plural(summary['boxes'], 'box', 'boxes')} "
                       f"({summary['format']}, {name} household) to {out} in {summary['seconds']} s "
                       f"({summary['images_per_second']} images/s)")

    @command(app, "capture", outputs={"out": "dir"})
    def capture_cmd(
        ctx: typer.Context,
        out: Path = typer.Option(..., "--out", help="Directory for the images and detections.json."),
        look: str = typer.Option("dining", "--look", help="Table to look at: kitchen-1, kitchen-2, kitchen-3, dining."),
        seed: int = typer.Option(0, "--seed", help="Seed of the household jitter, lighting and sensor noise."),
        views: int = typer.Option(3, "--views", help="Head poses sweeping the table (1 or more)."),
        detector: Optional[str] = typer.Option(None, "--detector", help=DETECTOR_HELP),
        label_map: Optional[str] = typer.Option(None, "--label-map", help=LABEL_MAP_HELP),
        json_out: bool = typer.Option(False, "--json", help="Print the detections JSON."),
    ) -> None:
        """Look at a table in the simulated household; save annotated RGB, depth and detections."""
        from breakfast_cli.world.world import open_world

        state = get_state(ctx)
        if look not in state.scene.tables:
            from breakfast_cli.base.errors import closest

            raise BreakfastError(f"unknown table '{look}'{closest(look, state.scene.tables)} "
                                 f"(tables: {', '.join(state.scene.tables)})")
        det = state.detector(detector, label_map)
        if out.exists() and not out.is_dir():
            raise BreakfastError(f"--out {out} exists and is not a directory")
        from breakfast_cli.synthetic.capture import observe_table

        with open_world(state.scene, state.catalog, seed=seed) as world:
            obs = observe_table(world, look, det, seed=seed, n_views=views)
        doc = write_capture(out, obs)
        if json_out:
            emit_json(doc)
        else:
            seen = ", ".join(d.label for d in obs.objects) or "nothing"
            typer.echo(f"{look}: saw {seen}; wrote {plural(len(obs.views), 'view')} to {out}")

    app.add_typer(perception_app, name="perception")


def write_capture(out: Path, obs) -> dict:
    """view{i}_rgb.png (raw), view{i}_annotated.png, view{i}_depth.png (uint16 mm), .npy (m), detections.json."""
    import json

    import cv2
    import numpy as np

    from breakfast_cli.base.outputs import staged_dir
    from breakfast_cli.perception.observe import annotate

    def png(path: Path, image) -> None:
        ok, data = cv2.imencode(".png", image)
        if not ok:
            raise BreakfastError(f"cannot encode {path.name}")
        path.write_bytes(data.tobytes())

    doc = {"table": obs.table, "objects": [d.as_dict() for d in obs.objects], "views": []}
    # built beside OUT and moved in when complete: a full disk leaves OUT as it was, never half a capture
    with staged_dir(out, "--out") as stage:
        for i, (frame, dets) in enumerate(obs.views):
            stem = f"view{i}"
            png(stage / f"{stem}_rgb.png", cv2.cvtColor(frame.rgb, cv2.COLOR_RGB2BGR))
            png(stage / f"{stem}_annotated.png", annotate(frame.rgb, dets))
            png(stage / f"{stem}_depth.png", frame.depth_mm())
            np.save(stage / f"{stem}_depth.npy", frame.depth)
            doc["views"].append({
                "rgb": f"{stem}_rgb.png", "annotated": f"{stem}_annotated.png", "depth_png_mm": f"{stem}_depth.png",
                "depth_npy_m": f"{stem}_depth.npy", **frame.camera_doc(),
                "detections": [d.as_dict() for d in dets],
            })
        (stage / "detections.json").write_text(json.dumps(doc, indent=2) + "\n", encoding="utf-8")
    return doc
