"""Verbose mode without a display: one note, no windows, nothing fails."""

import numpy as np

from overt_attention.explanation.debug_windows import DebugWindows, display_available, opencv_has_gui


def test_no_display_gives_one_note_and_show_does_nothing():
    notes = []
    windows = DebugWindows(True, notes.append, env={})
    image = np.zeros((10, 10, 3), dtype=np.uint8)
    for _ in range(5):
        windows.show({"camera": image})
    assert not windows.active
    assert len(notes) == 1 and "no display" in notes[0]


def test_a_display_with_a_headless_opencv_gives_one_note():
    notes = []
    windows = DebugWindows(True, notes.append, env={"DISPLAY": ":99"}, gui=False)
    windows.show({"camera": np.zeros((4, 4, 3), dtype=np.uint8)})
    assert not windows.active and len(notes) == 1 and "no GUI" in notes[0]


def test_not_wanted_is_silent():
    notes = []
    assert not DebugWindows(False, notes.append, env={"DISPLAY": ":0"}).active and notes == []


def test_the_installed_opencv_is_the_headless_build():
    # the project installs opencv-contrib-python-headless: windows are never attempted with it
    assert opencv_has_gui() is False
    assert display_available({"WAYLAND_DISPLAY": "wayland-0"}) and not display_available({"DISPLAY": ""})
