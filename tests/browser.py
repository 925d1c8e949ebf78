"""Headless Chromium (Debian's ``chromium`` and ``chromium-driver``, driven by selenium) for the
web viewer's tests and benchmark: a fresh profile, no network, no first-run or background work."""

from __future__ import annotations

import contextlib
import shutil
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import Any

CHROMIUM = ("chromium", "chromium-browser")
DRIVER = ("chromedriver",)
FLAGS = ("--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--window-size=1200,900", "--force-device-scale-factor=1")


def _which(names: tuple[str, ...]) -> str | None:
    return next((p for p in map(shutil.which, names) if p), None)


def missing() -> str | None:
    """Why the browser cannot run here (None: it can)."""
    if _which(CHROMIUM) is None:
        return "chromium is not installed (apt-get install chromium chromium-driver; .ci/run does)"
    if _which(DRIVER) is None:
        return "chromedriver is not installed (apt-get install chromium-driver; .ci/run does)"
    try:
        import selenium  # noqa: F401
    except ImportError:
        return "selenium is not installed (pip install -e '.[dev]')"
    return None


@contextlib.contextmanager
def chromium() -> Iterator[Any]:
    """A selenium driver of a headless Chromium with a fresh user-data dir, closed after."""
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    profile = tempfile.mkdtemp(prefix="roughnav-chromium-")
    opts = webdriver.ChromeOptions()
    opts.binary_location = _which(CHROMIUM)  # type: ignore[assignment]
    for f in (*FLAGS, f"--user-data-dir={profile}"):
        opts.add_argument(f)
    opts.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    driver = webdriver.Chrome(options=opts, service=Service(_which(DRIVER)))
    try:
        yield driver
    finally:
        driver.quit()
        shutil.rmtree(profile, ignore_errors=True)


def open_page(driver: Any, path: Path) -> None:
    """Load ``path`` from disk and wait until the viewer says it is ready."""
    from selenium.webdriver.support.ui import WebDriverWait

    driver.get(Path(path).resolve().as_uri())
    WebDriverWait(driver, 30).until(
        lambda d: d.execute_script("return !!(window.roughnav && window.roughnav.ready)"))


def console_errors(driver: Any) -> list[str]:
    """The page's console messages of level SEVERE (errors, uncaught exceptions)."""
    return [e["message"] for e in driver.get_log("browser") if e.get("level") == "SEVERE"]
