"""Debian's chromium, headless, driven over the DevTools protocol on a pipe (no extra packages).

rerun's web viewer is a WebAssembly app that needs seconds of real time to load and connect, so a
page is screenshotted repeatedly (``Page.captureScreenshot``) until a check on the picture passes;
``--virtual-time-budget`` with ``--screenshot`` would catch only the loading logo.
"""

from __future__ import annotations

import base64
import json
import os
import shutil
import subprocess
import tempfile
import time
from pathlib import Path
from typing import Callable, Optional

import cv2
import numpy as np

CHROMIUM_FLAGS = (
    "--headless=new", "--remote-debugging-pipe", "--no-sandbox", "--no-first-run", "--no-default-browser-check",
    "--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--disable-background-networking",
    "--disable-extensions", "--window-size=1280,800",
)


def chromium_path() -> Optional[str]:
    return shutil.which("chromium") or shutil.which("chromium-browser")


class HeadlessChromium:
    """One headless chromium with one page; ``close()`` ends it."""

    def __init__(self, log_path: Path) -> None:
        executable = chromium_path()
        if executable is None:
            raise RuntimeError("chromium is not installed (`make test` installs Debian's chromium)")
        self._profile = tempfile.mkdtemp(prefix="overt-attention-chromium-")
        to_chrome_read, self._to_chrome = os.pipe()
        self._from_chrome, from_chrome_write = os.pipe()

        def give_pipes() -> None:  # chromium reads commands on fd 3 and answers on fd 4
            read_end, write_end = os.dup(to_chrome_read), os.dup(from_chrome_write)
            os.dup2(read_end, 3)
            os.dup2(write_end, 4)

        self._log = open(log_path, "w")
        self.process = subprocess.Popen(
            [executable, *CHROMIUM_FLAGS, f"--user-data-dir={self._profile}", "about:blank"],
            preexec_fn=give_pipes, close_fds=False, stdout=self._log, stderr=subprocess.STDOUT,
            start_new_session=True,
        )
        os.close(to_chrome_read)
        os.close(from_chrome_write)
        self._buffer = b""
        self._next_id = 0
        self.events: list = []
        self._attach()

    def _attach(self) -> None:
        """Attach to the page (again, after a navigation that swapped its renderer)."""
        targets = self.call("Target.getTargets")["targetInfos"]
        page = next(t for t in targets if t["type"] == "page")
        self._session = self.call("Target.attachToTarget", {"targetId": page["targetId"], "flatten": True})["sessionId"]
        self.call("Page.enable", session=True)

    def call(self, method: str, params: Optional[dict] = None, *, session: bool = False) -> dict:
        """Send one DevTools command and return its result (events in between are skipped)."""
        self._next_id += 1
        message = {"id": self._next_id, "method": method, "params": params or {}}
        if session:
            message["sessionId"] = self._session
        os.write(self._to_chrome, json.dumps(message).encode() + b"\0")
        while True:
            while b"\0" not in self._buffer:
                chunk = os.read(self._from_chrome, 1 << 20)
                if not chunk:
                    raise RuntimeError("chromium closed its DevTools pipe")
                self._buffer += chunk
            raw, self._buffer = self._buffer.split(b"\0", 1)
            reply = json.loads(raw)
            if "method" in reply and len(self.events) < 200:
                self.events.append(reply["method"])
            if reply.get("id") == self._next_id:
                if "error" in reply:
                    raise RuntimeError(f"{method}: {reply['error']}")
                return reply.get("result", {})

    def open(self, url: str) -> None:
        self.call("Page.navigate", {"url": url}, session=True)

    def screenshot(self) -> np.ndarray:
        """The page as an (H, W, 3) RGB array."""
        try:
            result = self.call("Page.captureScreenshot", {"format": "png"}, session=True)
        except RuntimeError as error:
            if "Not attached" not in str(error):
                raise
            self._attach()
            result = self.call("Page.captureScreenshot", {"format": "png"}, session=True)
        data = base64.b64decode(result["data"])
        image = cv2.imdecode(np.frombuffer(data, dtype=np.uint8), cv2.IMREAD_COLOR)
        return cv2.cvtColor(image, cv2.COLOR_BGR2RGB)

    def screenshot_when(self, check: Callable[[np.ndarray], bool], timeout_s: float,
                        period_s: float = 2.0) -> np.ndarray:
        """Screenshots until ``check`` passes; returns that one, or the last one after ``timeout_s``."""
        deadline = time.monotonic() + timeout_s
        while True:
            image = self.screenshot()
            if check(image) or time.monotonic() > deadline:
                return image
            time.sleep(period_s)

    def close(self) -> None:
        if self.process.poll() is None:
            os.killpg(self.process.pid, 15)
            try:
                self.process.wait(10)
            except subprocess.TimeoutExpired:
                os.killpg(self.process.pid, 9)
                self.process.wait(5)
        for fd in (self._to_chrome, self._from_chrome):
            try:
                os.close(fd)
            except OSError:
                pass
        self._log.close()
        shutil.rmtree(self._profile, ignore_errors=True)
