"""docs/img/gui.png and gui-WxH.png: the study page in a real session, from a real run.

    .venv/bin/python scripts/gui_screenshot.py [--out docs/img/gui.png] [--breakfast milk-in-a-cup]
                                               [--sizes 1280x800,1024x768,800x600]

A temporary store is taught the paper's seven breakfasts, `breakfast gui --sim` serves it on
a free 127.0.0.1 port, and a headless Chromium asks for a surprise (the panel shows it and
why it is valid), then brings BREAKFAST with the simulated robot and waits until it is done:
the picture shows the last head-camera frame with its detection boxes, the room, the
per-object outcome and the dining table.  Then the same page at each of ``--sizes`` (a
laptop, a tablet, a small window) beside --out, as gui-WxH.png, as a participant sees it
without scrolling; each PNG is reduced to 256 colours to stay small.  Needs the gui extra, selenium and Debian's
chromium + chromium-driver.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=ROOT / "docs" / "img" / "gui.png")
    ap.add_argument("--breakfast", default="milk-in-a-cup")
    ap.add_argument("--sizes", default="1280x800,1024x768,800x600")
    args = ap.parse_args(argv)
    sizes = [tuple(int(v) for v in s.split("x")) for s in args.sizes.split(",") if s]

    from selenium.webdriver.common.by import By

    from gui_support import chromium, gui_server

    with tempfile.TemporaryDirectory(prefix="gui-shot-") as tmp:
        home = Path(tmp) / "home"
        subprocess.run([sys.executable, "-m", "breakfast_cli", "--home", str(home), "teach", "--from-file", "paper-7"],
                       check=True, capture_output=True)
        with gui_server(home, "--sim", "--seed", "1") as (url, _), chromium(Path(tmp), size=(1360, 1400)) as d:
            d.get(url)
            while d.execute_script("return document.body.dataset.ready") != "1":
                time.sleep(0.05)
            d.find_element(By.ID, "surprise").click()
            while not d.find_element(By.ID, "surprise-panel").is_displayed():
                time.sleep(0.05)
            d.find_element(By.ID, "name").send_keys(args.breakfast)
            d.find_element(By.ID, "bring").click()
            t0 = time.monotonic()
            while "The robot is done" not in d.find_element(By.ID, "message").text:
                if time.monotonic() - t0 > 600 or "rror" in d.find_element(By.ID, "message").text:
                    raise SystemExit(f"the run did not finish: {d.find_element(By.ID, 'message').text}")
                time.sleep(0.1)
            time.sleep(0.5)  # the last room view and the dining table's picture
            args.out.parent.mkdir(parents=True, exist_ok=True)
            d.save_screenshot(str(args.out))
            small(args.out)
            print(f"wrote {args.out}")
            for w, h in sizes:
                d.set_window_size(w, h)
                time.sleep(0.5)
                out = args.out.with_name(f"gui-{w}x{h}.png")
                d.save_screenshot(str(out))
                small(out)
                print(f"wrote {out}")
    return 0


def small(path: Path) -> None:
    """The same picture in 256 colours (a page's flat colours survive; the camera's dither)."""
    from PIL import Image

    Image.open(path).convert("RGB").quantize(256, method=Image.Quantize.MEDIANCUT).save(path, optimize=True)


if __name__ == "__main__":
    sys.exit(main())
