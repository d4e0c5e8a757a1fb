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


def _main_colours(pixels: np.ndarray, count: int = 3):
    """The most frequent saturated colours of an image (quantised to 16 levels a channel)."""
    flat = pixels.reshape(-1, 3).astype(int)
    saturated = flat[(flat.max(axis=1) - flat.min(axis=1)) > 60]
    keys, freq = np.unique(saturated // 16, axis=0, return_counts=True)
    order = np.argsort(-freq)[:count]
    return [tuple(int(v) for v in keys[i] * 16 + 8) for i in order], freq[order] / len(flat)


def test_the_live_view_shows_the_node_s_camera_from_the_simulator(ros_client):
    """The whole path: simulator camera → node → /overtAttention/debug/camera → view → browser."""
    rospy = ros_client
    from sensor_msgs.msg import Image

    from overt_attention.ros import conversions as conv
    from overt_attention.ros.debug_topics import CAMERA_IMAGE_TOPIC
    from overt_attention.ros.messages import setMode

    from conftest import TopicWatcher

    rospy.set_param("/use_sim_time", True)
    sim = Process("sim", overt_attention("sim", "one_person", "--real-time-factor", "1.0", "--wait-for-subscribers", "0"))
    node = view = browser = None
    try:
        time.sleep(2.0)
        node = Process("node", overt_attention("node", "_platform:=simulator"))
        rospy.wait_for_service("/overtAttention/set_mode", timeout=30)
        assert rospy.ServiceProxy("/overtAttention/set_mode", setMode)(state="social").mode_set_success == 1
        view = Process("view", overt_attention("view", "--duration", "240"))
        wait_until(lambda: "open http://" in view.log() or view.popen.poll() is not None, 60.0, "the view's address")
        url = re.search(r"open (http://127\.0\.0\.1:\d+/\?url=ws://127\.0\.0\.1:\d+)", view.log()).group(1)
        camera = TopicWatcher(rospy, CAMERA_IMAGE_TOPIC, Image)
        wait_until(lambda: camera.latest() is not None, 30, "the node published no debug camera image")
        reference = conv.image_from_msg(camera.latest(), 0.0).pixels
        camera.close()
        colours, shares = _main_colours(reference)
        assert shares[0] > 0.02, "the simulated camera shows no saturated colour to look for"

        def shows(image: np.ndarray) -> bool:
            return all(colour_mask(image, colour, tolerance=20).sum() > 0.25 * share * 0.3 * image.size / 3
                       for colour, share in zip(colours[:2], shares[:2]))

        browser = HeadlessChromium(BUILD / "test-artifacts" / "chromium-sim.log") if _artifacts() else None
        browser.open(url)
        screenshot = browser.screenshot_when(shows, timeout_s=120.0)
        import cv2

        cv2.imwrite(str(BUILD / "test-artifacts" / "live_view_sim.png"), cv2.cvtColor(screenshot, cv2.COLOR_RGB2BGR))
        assert screenshot.std() > 10.0, "the page is blank"
        assert shows(screenshot), f"the camera's colours {colours[:2]} are not in the page"
    finally:
        if browser is not None:
            browser.close()
        for process in (view, node, sim):
            if process is not None:
                process.stop()
        rospy.set_param("/use_sim_time", False)
