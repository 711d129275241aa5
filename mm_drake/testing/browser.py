"""A headless Chromium's screenshot of a page (software WebGL), for the browser tests and
scripts/benchmark_meshcat.py; found on PATH (scripts/setup.sh installs
chromium-headless-shell)."""

from __future__ import annotations

import pathlib
import re
import shutil
import subprocess
import tempfile

BROWSERS = ("chromium-headless-shell", "chromium", "chromium-browser", "google-chrome")


def find_browser() -> str | None:
    """A headless Chromium on PATH (Debian's chromium-headless-shell first), or None."""
    for name in BROWSERS:
        if path := shutil.which(name):
            return path
    return None


def screenshot(
    page, png, size=(1000, 800), budget_ms: int = 10000, browser=None, timeout_s: float = 120.0
) -> pathlib.Path:
    """A PNG of the page (a file or a URL) as headless Chromium renders it, WebGL in software
    (SwiftShader), after `budget_ms` of the page's virtual time (a recording has played)."""
    browser = browser or find_browser()
    if browser is None:
        raise FileNotFoundError(
            "no headless Chromium on PATH (Debian's "
            "chromium-headless-shell; scripts/setup.sh installs it)"
        )
    page = str(page)
    url = page if re.match(r"^[a-z]+://", page) else pathlib.Path(page).resolve().as_uri()
    png = pathlib.Path(png).resolve()
    headless = [] if pathlib.Path(browser).name == "chromium-headless-shell" else ["--headless"]
    with tempfile.TemporaryDirectory() as profile:
        subprocess.run(
            [
                browser,
                *headless,
                "--no-sandbox",
                "--use-angle=swiftshader",
                "--enable-unsafe-swiftshader",
                "--hide-scrollbars",
                f"--user-data-dir={profile}",
                f"--window-size={size[0]},{size[1]}",
                f"--virtual-time-budget={budget_ms}",
                f"--screenshot={png}",
                url,
            ],
            check=True,
            capture_output=True,
            timeout=timeout_s,
        )
    if not png.exists():
        raise RuntimeError(f"{browser} wrote no screenshot of {url}")
    return png
