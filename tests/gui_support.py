"""A `breakfast gui` server as a real process, and a headless Chromium to click through it."""

from __future__ import annotations

import contextlib
import json
import os
import queue
import shutil
import signal
import subprocess
import sys
import threading

import pytest

CHROMIUM_FLAGS = ("--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                  "--disable-background-networking", "--disable-component-update", "--disable-sync")


def browser_or_skip():
    """(chromium, chromedriver) paths; skipped with the reason when missing, failed under CI=true."""
    missing = [name for name in ("chromium", "chromedriver") if shutil.which(name) is None]
    try:
        import selenium  # noqa: F401
    except ImportError:
        missing.append("selenium (the test extra)")
    if missing:
        why = f"browser tests need {', '.join(missing)} (apt-get install chromium chromium-driver; .ci/run does)"
        if os.environ.get("CI") == "true":
            pytest.fail(why)
        pytest.skip(why)
    return shutil.which("chromium"), shutil.which("chromedriver")


@contextlib.contextmanager
def chromium(tmp_path, size=(1400, 1800)):
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    binary, driver_path = browser_or_skip()
    options = webdriver.ChromeOptions()
    for flag in CHROMIUM_FLAGS:
        options.add_argument(flag)
    profile = tmp_path / "chromium-profile"
    profile.mkdir(exist_ok=True)
    options.add_argument(f"--user-data-dir={profile}")
    options.add_argument(f"--window-size={size[0]},{size[1]}")
    options.binary_location = binary
    driver = webdriver.Chrome(options=options, service=Service(driver_path))
    try:
        yield driver
    finally:
        driver.quit()


@contextlib.contextmanager
def gui_server(home, *args, timeout: float = 90.0):
    """`breakfast --home HOME gui --port 0 ARGS` on 127.0.0.1; yields (url, process); stopped by pid.
    With --json among ARGS, ``process.started`` is the line it printed, parsed."""
    cmd = [sys.executable, "-m", "breakfast_cli", "--home", str(home), "gui", "--port", "0", *map(str, args)]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, bufsize=1)
    lines: queue.Queue = queue.Queue()
    threading.Thread(target=lambda: [lines.put(line) for line in proc.stdout], daemon=True).start()
    err: list[str] = []
    threading.Thread(target=lambda: err.extend(proc.stderr), daemon=True).start()
    try:
        url = None
        while url is None:
            try:
                line = lines.get(timeout=timeout)
            except queue.Empty:
                raise AssertionError(f"no URL from breakfast gui; stderr: {''.join(err)}") from None
            if line.lstrip().startswith("{"):  # --json
                proc.started = json.loads(line)
                url = proc.started["url"]
            elif "http://" in line:
                url = line[line.index("http://"):].strip()
        proc.stderr_lines = err
        yield url, proc
    finally:
        if proc.poll() is None:
            os.kill(proc.pid, signal.SIGTERM)
            try:
                proc.wait(15)
            except subprocess.TimeoutExpired:
                os.kill(proc.pid, signal.SIGKILL)
                proc.wait(5)
