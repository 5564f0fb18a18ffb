"""`breakfast --help` and symbolic `serve` must not pull in heavy libraries."""

import json
import subprocess
import sys
import textwrap

HEAVY = ["scipy.stats", "pybullet", "cv2", "matplotlib", "dask", "distributed", "gymnasium", "foxglove", "mcap"]


def modules_after(args, home):
    probe = textwrap.dedent(
        f"""
        import json, sys
        sys.argv = ["breakfast", *{list(map(str, args))!r}]
        from breakfast_cli.command_line.entry import main
        try:
            main()
        except SystemExit:
            pass
        sys.stderr.write(json.dumps(sorted(sys.modules)))
        """
    )
    proc = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, env={"BREAKFAST_HOME": str(home), "PATH": ""})
    return set(json.loads(proc.stderr.strip().splitlines()[-1]))


def test_help_and_serve_stay_light(tmp_path):
    home = tmp_path / "h"
    modules_after(["teach", "--from-file", "paper-7"], home)
    for args in (["--help"], ["serve"], ["serve", "fruit-plate", "--json"]):
        loaded = modules_after(args, home)
        assert not [m for m in HEAVY if m in loaded], args
    assert "numpy" not in modules_after(["--help"], home)


def test_detectors_do_not_import_each_other():
    """The built-in detector and the YOLO loader share perception/detection.py: yolo.py never
    imports detector.py, and detector.py reaches yolo.py only inside load_detector's dispatch."""
    import ast
    from pathlib import Path

    pkg = Path(__file__).resolve().parent.parent / "breakfast_cli" / "perception"

    def imported(name, top_level_only=False):
        tree = ast.parse((pkg / f"{name}.py").read_text())
        nodes = tree.body if top_level_only else list(ast.walk(tree))
        return {node.module for node in nodes if isinstance(node, ast.ImportFrom) and node.module} | {
            alias.name for node in nodes if isinstance(node, ast.Import) for alias in node.names}

    assert "breakfast_cli.perception.detector" not in imported("yolo")
    assert "breakfast_cli.perception.yolo" not in imported("detector", top_level_only=True)
    assert "breakfast_cli.perception.detection" in imported("yolo") & imported("detector")
