"""The console in a real browser: Debian's Chromium, headless, driven by Playwright with the system browser.

Opens the page, types a command, sees it heard and understood and the robot move on the map, presses the
stop, and saves a screenshot (to $VTA_SCREENSHOT too when set: the README's docs/images/console.png).
Without chromium the test is skipped with the reason, except in CI (CI=true), where .ci/run installs it
and its absence is a failure.
"""
from __future__ import annotations

import os
import shutil
from pathlib import Path

import httpx
import pytest

CHROMIUM = shutil.which("chromium") or "/usr/bin/chromium"
ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
        "--disable-background-networking", "--disable-component-update", "--disable-sync"]


def _browser_or_skip():
    missing = []
    if not Path(CHROMIUM).exists():
        missing.append("Debian's chromium (apt-get install -y chromium)")
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        sync_playwright = None
        missing.append("playwright (pip install -e '.[test]')")
    if missing:
        why = "the console test needs " + " and ".join(missing)
        if os.environ.get("CI"):
            pytest.fail(why + ": .ci/run installs it, so this is a broken CI set-up")
        pytest.skip(why)
    return sync_playwright


def test_console_types_sees_moves_and_stops(server, tmp_path):
    sync_playwright = _browser_or_skip()
    room = httpx.get(server + "/api/v1/robot/status").json()["room"]
    target = "kitchen" if room in ("bedroom", "bathroom", "office") else "bedroom"
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=ARGS)
        try:
            page = browser.new_page(viewport={"width": 1280, "height": 760})
            errors: list[str] = []
            page.on("pageerror", lambda e: errors.append(str(e)))
            page.goto(server + "/")
            page.wait_for_function("document.getElementById('conn').textContent === 'connected'", timeout=20_000)
            page.wait_for_function("document.getElementById('map').dataset.robotX !== undefined", timeout=20_000)
            x0 = float(page.eval_on_selector("#map", "c => c.dataset.robotX"))
            y0 = float(page.eval_on_selector("#map", "c => c.dataset.robotY"))
            page.fill("#command-input", f"go to the {target}")
            page.press("#command-input", "Enter")
            page.wait_for_function(f"document.getElementById('transcript').textContent.includes('go to the {target}')",
                                   timeout=20_000)
            page.wait_for_function("document.getElementById('understood').textContent.includes('navigate')",
                                   timeout=20_000)
            # the robot moves on the map: its drawn position leaves where it was
            page.wait_for_function(
                f"(() => {{ const d = document.getElementById('map').dataset;"
                f" return Math.hypot(d.robotX - {x0}, d.robotY - {y0}) > 0.3; }})()", timeout=60_000)
            page.click("#stop")
            page.wait_for_function("[...document.querySelectorAll('#log li')].some(li => li.textContent.startsWith('stopped in'))",
                                   timeout=10_000)
            page.wait_for_function("document.getElementById('robot-line').textContent.includes('stopped')", timeout=10_000)
            shot = tmp_path / "console.png"
            page.screenshot(path=str(shot))
            assert shot.stat().st_size > 10_000
            if os.environ.get("VTA_SCREENSHOT"):
                shutil.copy(shot, os.environ["VTA_SCREENSHOT"])
            assert not errors, errors
        finally:
            browser.close()
    st = httpx.get(server + "/api/v1/robot/status").json()
    assert st["stopped"] and st["speed"] < 0.05
