"""`overt-attention view` in a real headless chromium: the page loads from the local server and shows the camera.

The camera stream here is a published debug image of known colours (red on the left, yellow on the
right, so neither is one of the viewer's own colours); the screenshot must show both, in that
order, over a real share of the page, and must not be blank. The screenshot is kept in
``build/test-artifacts/live_view.png`` for a person to look at.
"""

from __future__ import annotations

import re
import threading
import time

import numpy as np
import pytest

from conftest import BUILD, Process, overt_attention, wait_until
from headless_browser import HeadlessChromium

pytestmark = pytest.mark.ros

RED = (230, 20, 20)
YELLOW = (230, 230, 20)
ARTIFACT = BUILD / "test-artifacts" / "live_view.png"


def _camera_picture(height: int = 240, width: int = 320) -> np.ndarray:
    image = np.zeros((height, width, 3), dtype=np.uint8)
    image[:, : width // 2] = RED
    image[:, width // 2:] = YELLOW
    return image


def colour_mask(image: np.ndarray, colour, tolerance: int = 25) -> np.ndarray:
    return np.all(np.abs(image.astype(int) - np.array(colour)) <= tolerance, axis=2)


def shows_the_camera(image: np.ndarray) -> bool:
    red, yellow = colour_mask(image, RED), colour_mask(image, YELLOW)
    share = image.shape[0] * image.shape[1] * 0.01
    return red.sum() > share and yellow.sum() > share


def _publish_until(stop: threading.Event, publisher, events_publisher, ros) -> None:
    from overt_attention.ros import conversions as conv
    from overt_attention.ros.messages import AttentionEvent
    from overt_attention.types import CameraFrame

    picture = _camera_picture()
    count = 0
    while not stop.is_set():
        publisher.publish(conv.image_to_msg(CameraFrame(ros.get_time(), picture)))
        if count % 10 == 0:
            event = AttentionEvent(kind=AttentionEvent.TARGET_CHANGED, mode="scanning", target_id=f"place:{count}",
                                   score=0.5, runner_up_score=float("nan"), reason="test pattern")
            event.header.stamp = ros.Time.now()
            events_publisher.publish(event)
        count += 1
        stop.wait(0.2)


def test_the_live_view_shows_the_camera_in_a_headless_browser(ros_client):
    rospy = ros_client
    from sensor_msgs.msg import Image

    from overt_attention.ros.debug_topics import CAMERA_IMAGE_TOPIC, EVENTS_TOPIC
    from overt_attention.ros.messages import AttentionEvent

    camera = rospy.Publisher(CAMERA_IMAGE_TOPIC, Image, queue_size=1)
    events = rospy.Publisher(EVENTS_TOPIC, AttentionEvent, queue_size=10)
    view = Process("view", overt_attention("view", "--duration", "240"))
    stop = threading.Event()
    publisher = threading.Thread(target=_publish_until, args=(stop, camera, events, rospy), daemon=True)
    browser = None
    try:
        wait_until(lambda: "open http://" in view.log() or view.popen.poll() is not None, 60.0, "the view's address")
        match = re.search(r"open (http://127\.0\.0\.1:\d+/\?url=ws://127\.0\.0\.1:\d+)", view.log())
        assert match, view.log()
        wait_until(lambda: camera.get_num_connections() > 0, 30.0, "the view subscribing to the debug camera")
        publisher.start()
        browser = HeadlessChromium(BUILD / "test-artifacts" / "chromium.log") if _artifacts() else None
        started = time.monotonic()
        browser.open(match.group(1))
        screenshot = browser.screenshot_when(shows_the_camera, timeout_s=120.0)
        loaded_s = time.monotonic() - started
        _save(screenshot)
        print(f"live view showed the camera after {loaded_s:.1f} s; screenshot {ARTIFACT}")
        assert screenshot.std() > 10.0, "the page is blank"
        assert shows_the_camera(screenshot), f"no camera colours in the page after {loaded_s:.0f} s: {ARTIFACT}"
        red_cols = np.nonzero(colour_mask(screenshot, RED))[1]
        yellow_cols = np.nonzero(colour_mask(screenshot, YELLOW))[1]
        assert np.median(red_cols) < np.median(yellow_cols), "the camera image is drawn mirrored"
        assert view.popen.poll() is None, view.log()
    finally:
        stop.set()
        if browser is not None:
            browser.close()
        camera.unregister()
        events.unregister()
        assert view.stop() in (0, None), view.log()


def _artifacts() -> bool:
    ARTIFACT.parent.mkdir(parents=True, exist_ok=True)
    return True


def _save(image: np.ndarray) -> None:
    import cv2

    cv2.imwrite(str(ARTIFACT), cv2.cvtColor(image, cv2.COLOR_RGB2BGR))
