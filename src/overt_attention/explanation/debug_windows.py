"""The verbose mode's OpenCV windows of the debug images, only where a display can show them.

Without a display (``DISPLAY``/``WAYLAND_DISPLAY`` unset) or with an OpenCV built without a GUI
(the headless wheel the project installs), there are no windows: one note says so, and nothing
fails. A window that fails later (the display went away) turns the windows off with one note.
"""

from __future__ import annotations

import os
import re
from typing import Callable, Dict, Mapping, Optional

import numpy as np


def display_available(env: Optional[Mapping[str, str]] = None) -> bool:
    env = os.environ if env is None else env
    return bool(env.get("DISPLAY") or env.get("WAYLAND_DISPLAY"))


def opencv_has_gui() -> bool:
    """False for an OpenCV built without a GUI backend (``GUI: NONE`` in its build information)."""
    import cv2

    match = re.search(r"^\s*GUI:\s*(\S+)", cv2.getBuildInformation(), re.MULTILINE)
    return match is not None and match.group(1).upper() != "NONE"


class DebugWindows:
    """Shows RGB images in named windows when it can; otherwise one note and nothing else."""

    def __init__(self, wanted: bool, note: Callable[[str], None], *, env: Optional[Mapping[str, str]] = None,
                 gui: Optional[bool] = None) -> None:
        self._note = note
        self.active = False
        if not wanted:
            return
        if not display_available(env):
            note("verbose mode: no display (DISPLAY is not set), so the debug images are not shown in windows; "
                 "they are on the /overtAttention/debug/* topics")
        elif not (opencv_has_gui() if gui is None else gui):
            note("verbose mode: this OpenCV has no GUI, so the debug images are not shown in windows; "
                 "they are on the /overtAttention/debug/* topics")
        else:
            self.active = True

    def show(self, images: Dict[str, np.ndarray]) -> None:
        if not self.active or not images:
            return
        import cv2

        try:
            for name, pixels in images.items():
                cv2.imshow(name, cv2.cvtColor(pixels, cv2.COLOR_RGB2BGR))
            cv2.waitKey(1)
        except cv2.error as error:
            self.active = False
            self._note(f"verbose mode: the debug windows failed ({error}); they are off from now on")
