"""A three-participant study, scripted in a headless browser, and its `study report`.

    .venv/bin/python scripts/study_demo.py --out study-demo [--sim] [--record]

Three participants one after another, each in a store of their own taught the paper's seven
breakfasts, each a `breakfast gui` session (`--participant P0N --condition A|B`): the
participant teaches a breakfast, asks for the least eaten one, then for a breakfast by name,
asks for a surprise, has the robot set it up, and accepts it (P01, P03) or rejects it (P02).
With --sim the simulated robot does the Bring's; with --record each one is an MCAP replay.
Then `breakfast study report` over the three logs writes OUT/report.  Needs the gui extra,
selenium and Debian's chromium + chromium-driver.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))

PEOPLE = (("P01", "A", True, "milk-in-a-cup"), ("P02", "B", False, "fruit-plate"), ("P03", "A", True, "milk-in-a-cup"))


def _wait(d, cond, timeout=900):
    t0 = time.monotonic()
    while not cond():
        if time.monotonic() - t0 > timeout:
            raise SystemExit(f"timed out; the page says: {d.find_element('id', 'message').text}")
        time.sleep(0.1)


def session(out: Path, who: str, condition: str, accept: bool, named: str, sim: bool, record: bool) -> Path:
    from selenium.webdriver.common.by import By

    from gui_support import chromium, gui_server

    home = out / who
    subprocess.run([sys.executable, "-m", "breakfast_cli", "--home", str(home), "teach", "--from-file", "paper-7"],
                   check=True, capture_output=True)
    args = ["--sim" if sim else "--no-sim", "--seed", "1", "--participant", who, "--condition", condition]
    if record and sim:
        args += ["--record", str(out / "replays")]
    with gui_server(home, *args) as (url, _), chromium(out / "browser", size=(1280, 800)) as d:
        d.get(url)
        _wait(d, lambda: d.execute_script("return document.body.dataset.ready") == "1", 60)

        def say():
            return d.find_element(By.ID, "message").text

        def act(button, until):
            d.find_element(By.ID, button).click()
            _wait(d, lambda: until in say() or "Error" in say())
            print(f"  {who} {button}: {say()}")

        d.find_element(By.ID, "name").send_keys("jam-toast")
        d.find_element(By.ID, "picker-summary").click()
        for item in ("bread", "jam", "knife"):
            d.find_element(By.CSS_SELECTOR, f"#items input[value={item}]").click()
        act("teach", "Taught")
        d.find_element(By.ID, "name").clear()
        act("bring", "done" if sim else "Planned")
        d.find_element(By.ID, "name").send_keys(named)
        act("bring", "done" if sim else "Planned")
        act("surprise", "Here is a new breakfast")
        act("surprise-bring", "done" if sim else "Planned")
        act("surprise-accept" if accept else "surprise-reject", "Kept as" if accept else "will not be proposed")
    return home / "gui_log.jsonl"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, required=True)
    ap.add_argument("--sim", action="store_true")
    ap.add_argument("--record", action="store_true")
    args = ap.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "browser").mkdir(exist_ok=True)
    t0, c0 = time.monotonic(), time.process_time()
    logs = [session(args.out, *p, args.sim, args.record) for p in PEOPLE]
    subprocess.run([sys.executable, "-m", "breakfast_cli", "study", "report", *map(str, logs), "--out",
                    str(args.out / "report")], check=True)
    print(f"three sessions and the report in {time.monotonic() - t0:.0f} wall s; {args.out / 'report' / 'report.md'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
