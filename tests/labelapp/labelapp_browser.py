"""Driving ``doorbench label`` as a person would: the server in a subprocess, the page in
Debian's Chromium through Playwright, every click and key press counted."""

from __future__ import annotations

import contextlib
import os
import signal
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import doorbench

CHROMIUM = Path("/usr/bin/chromium")
CHROMIUM_ARGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
]


class Server:
    """``doorbench label REC --labels OUT --port 0`` in a subprocess; ``url`` once it listens."""

    def __init__(self, recording: Path, labels: Path, *extra: str) -> None:
        env = dict(os.environ)
        toolkit = str(Path(doorbench.__file__).resolve().parents[1])
        env["PYTHONPATH"] = os.pathsep.join([toolkit, env.get("PYTHONPATH", "")])
        self.proc = subprocess.Popen(
            [
                sys.executable,
                "-m",
                "doorbench.cli",
                "label",
                str(recording),
                "--labels",
                str(labels),
                "--port",
                "0",
                *extra,
            ],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
            env=env,
        )
        assert self.proc.stdout is not None
        lines = []
        for line in self.proc.stdout:
            lines.append(line)
            if "open http://" in line:
                self.url = line.split("open ", 1)[1].split()[0]
                break
        else:
            err = self.proc.stderr.read() if self.proc.stderr else ""
            raise RuntimeError(f"doorbench label did not start: {''.join(lines)} {err}")
        self.host, port = self.url.split("//")[1].rstrip("/").split(":")
        self.port = int(port)

    def kill(self) -> None:
        """SIGKILL: no shutdown hook, no flush; what is on disk is what survives."""
        if self.proc.poll() is None:
            os.kill(self.proc.pid, signal.SIGKILL)
            self.proc.wait(10)

    def stop(self) -> None:
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGINT)
            try:
                self.proc.wait(20)
            except subprocess.TimeoutExpired:
                self.kill()
        for stream in (self.proc.stdout, self.proc.stderr):
            if stream is not None:
                stream.close()


@contextlib.contextmanager
def browser_page(width: int = 1280, height: int = 860) -> Iterator[Any]:
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=str(CHROMIUM), args=CHROMIUM_ARGS)
        try:
            page = browser.new_page(viewport={"width": width, "height": height})
            errors: list[str] = []
            page.on("pageerror", lambda e: errors.append(str(e)))
            page.on("dialog", lambda d: (errors.append(f"dialog: {d.message}"), d.dismiss()))
            page.errors = errors  # type: ignore[attr-defined]
            yield page
        finally:
            browser.close()


class Labeller:
    """The page, with the clicks (mouse actions: a click or a drag) and key presses counted."""

    def __init__(self, page: Any, url: str) -> None:
        self.page = page
        self.clicks = 0
        self.keys = 0
        page.goto(url)
        self.settle()
        self.scale = page.evaluate("() => S.scale")

    @property
    def origin(self) -> tuple[float, float]:
        """Where the frame's canvas is on the page now."""
        box = self.page.locator("#frame").bounding_box()
        return box["x"], box["y"]

    def settle(self) -> None:
        """Wait until no load or save is in flight."""
        self.page.wait_for_function(
            "() => document.body.dataset.busy === '0' && document.body.dataset.frame !== ''"
        )

    @property
    def frame(self) -> int:
        return int(self.page.evaluate("() => S.index"))

    def state(self, expr: str) -> Any:
        return self.page.evaluate(f"() => JSON.parse(JSON.stringify({expr}))")

    def css(self, u: float, v: float) -> tuple[int, int]:
        """The whole page pixel nearest an image point (a mouse lands on whole pixels)."""
        left, top = self.origin
        return round(left + u * self.scale), round(top + v * self.scale)

    def image_point(self, x: float, y: float) -> tuple[float, float]:
        left, top = self.origin
        return (x - left) / self.scale, (y - top) / self.scale

    def click(self, u: float, v: float) -> tuple[float, float]:
        """Click near the image point (u, v); returns the image point really clicked."""
        x, y = self.css(u, v)
        self.page.mouse.click(x, y)
        self.clicks += 1
        self.settle()
        return self.image_point(x, y)

    def drag(self, a: tuple[float, float], b: tuple[float, float]) -> None:
        m = self.page.mouse
        m.move(*self.css(*a))
        m.down()
        m.move(*self.css(*b), steps=4)
        m.up()
        self.clicks += 1
        self.settle()

    def button(self, selector: str) -> None:
        self.page.locator(selector).click()
        self.clicks += 1
        self.settle()

    def key(self, key: str) -> None:
        self.page.keyboard.press(key)
        self.keys += 1
        self.settle()

    def type_id(self, door: int, text: str) -> None:
        """Replace a door's id in the side panel: click, select all, type, Enter."""
        field = self.page.locator("#doors li").nth(door).locator("input")
        field.click()
        self.page.keyboard.press("Control+A")
        self.page.keyboard.type(text)
        self.page.keyboard.press("Enter")
        self.page.locator("#frame").focus()
        self.clicks += 1
        self.keys += len(text) + 2
        self.settle()

    def saved(self) -> None:
        self.page.wait_for_selector("#status[data-state='saved']")
        self.settle()
