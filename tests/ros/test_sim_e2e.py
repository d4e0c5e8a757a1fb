"""The node and the simulated Pepper over a real master, on simulation time, judged by the ground truth.

One simulator (``overt-attention sim one_person``, faster than real time) and one node
(``_platform:=simulator``, ``/use_sim_time`` true) run for the whole module. Targets are found in
the camera images that come over ROS (the face by template matching with its photo, the box by its
colour), not only by geometry.
"""

from __future__ import annotations

import json
import math
import time

import cv2
import numpy as np
import pytest

from overt_attention.perception.geometry import CameraModel, CAMERAS
from overt_attention.sim.people import FACE_SIZE_M
from overt_attention.sim.render import face_image
from overt_attention.sim.scenario import load_scenario

from conftest import Process, TopicWatcher, head_of, overt_attention, settled, wait_until

pytestmark = pytest.mark.ros

SCENARIO = load_scenario("one_person")
CAMERA = CameraModel.for_camera(CAMERAS[SCENARIO.camera.name], SCENARIO.camera.width_px, SCENARIO.camera.height_px)
#: Faster than real time when the machine allows; the simulator falls back to its best otherwise.
REAL_TIME_FACTOR = "2.0"
#: The rendered face quad shows its photo mirrored (the quad's front faces the camera).
FACE_TEMPLATE = np.ascontiguousarray(cv2.cvtColor(face_image(SCENARIO.people[0].face), cv2.COLOR_RGB2GRAY)[:, ::-1])


def find_face_px(pixels: np.ndarray) -> tuple:
    """Centre (x, y) in continuous pixels and score of the best match of the face photo over scales."""
    grey = cv2.cvtColor(pixels, cv2.COLOR_RGB2GRAY).astype(np.float32)
    best = (-2.0, None)
    for width in range(12, 90):
        height = int(round(width * FACE_SIZE_M[1] / FACE_SIZE_M[0] * CAMERA.fy_px / CAMERA.fx_px))
        if height >= grey.shape[0] or width >= grey.shape[1]:
            break
        template = cv2.resize(FACE_TEMPLATE, (width, height), interpolation=cv2.INTER_AREA).astype(np.float32)
        _, score, _, corner = cv2.minMaxLoc(cv2.matchTemplate(grey, template, cv2.TM_CCOEFF_NORMED))
        if score > best[0]:
            best = (score, (corner[0] + width / 2.0, corner[1] + height / 2.0))
    return best[1], best[0]


def find_colour_px(pixels: np.ndarray, colour) -> tuple:
    """Bounding-box centre (x, y) and pixel count of the pixels whose chromaticity is ``colour``'s."""
    rgb = pixels.astype(float) + 1.0
    target = np.asarray(colour, dtype=float) + 1e-3
    chroma = rgb / rgb.sum(axis=2, keepdims=True)
    distance = np.abs(chroma - target / target.sum()).sum(axis=2)
    rows, cols = np.nonzero(distance < 0.08)
    if rows.size == 0:
        return None, 0
    return ((cols.min() + cols.max() + 1) / 2.0, (rows.min() + rows.max() + 1) / 2.0), int(rows.size)


def angle_from_axis_deg(x_px: float, y_px: float) -> float:
    cx, cy = CAMERA.centre_px
    dx, dy = (x_px - cx) / CAMERA.fx_px, (y_px - cy) / CAMERA.fy_px
    return math.degrees(math.atan(math.hypot(dx, dy)))


@pytest.fixture(scope="module")
def system(ros_client, tmp_path_factory):
    import rospy
    from sensor_msgs.msg import Image, JointState
    from std_msgs.msg import String

    from overt_attention.ros.messages import Status, face_detection_msg_file, setMode

    rospy.set_param("/use_sim_time", True)
    log = tmp_path_factory.mktemp("sim") / "ground_truth.jsonl"
    # The node starts once the simulator is up here, so the simulator need not wait for it.
    sim = Process("sim", overt_attention("sim", "one_person", "--real-time-factor", REAL_TIME_FACTOR,
                                         "--ground-truth-log", str(log), "--wait-for-subscribers", "0"))
    truth = TopicWatcher(rospy, "/overtAttention/sim/ground_truth", String)
    wait_until(lambda: truth.latest() is not None, 30, "the simulator published no ground truth")
    node = Process("node", overt_attention("node", "_platform:=simulator"))
    joints = TopicWatcher(rospy, "/joint_states", JointState)
    faces = TopicWatcher(rospy, "/faceDetection/data", face_detection_msg_file)
    images = TopicWatcher(rospy, "/naoqi_driver/camera/front/image_raw", Image)
    status = TopicWatcher(rospy, "/overtAttention/mode", Status)
    rospy.wait_for_service("/overtAttention/set_mode", timeout=30)
    set_mode = rospy.ServiceProxy("/overtAttention/set_mode", setMode, persistent=True)
    wait_until(lambda: status.latest() is not None and images.latest() is not None, 30, "node or camera not up")

    class System:
        pass

    s = System()
    s.sim, s.node, s.truth, s.joints, s.faces, s.images, s.status, s.set_mode, s.log = (
        sim, node, truth, joints, faces, images, status, set_mode, log)
    yield s
    set_mode.close()
    for watcher in (truth, joints, faces, images, status):
        watcher.close()
    node_code = node.stop()
    sim_code = sim.stop()
    rospy.set_param("/use_sim_time", False)
    assert node_code == 0, node.log()
    assert sim_code == 0, sim.log()


def latest_truth(system) -> dict:
    return json.loads(system.truth.latest().data)


def wait_still(system, timeout_s: float = 20.0) -> float:
    """Wait until the head is still; returns the simulation time of the last joint state."""
    wait_until(lambda: settled(system.joints), timeout_s, "the head did not come to rest")
    return system.joints.latest().header.stamp.to_sec()


def image_after(system, stamp_s: float):
    """The first camera image rendered at or after ``stamp_s`` of simulation time, as RGB pixels."""
    from overt_attention.ros import conversions as conv

    def fresh():
        msg = system.images.latest()
        return msg is not None and msg.header.stamp.to_sec() >= stamp_s

    wait_until(fresh, 10, f"no image rendered after {stamp_s:.2f} s")
    return conv.image_from_msg(system.images.latest(), 0.0)


def test_simulation_runs_on_simulation_time(system):
    import rospy
    from rosgraph_msgs.msg import Clock

    clock = TopicWatcher(rospy, "/clock", Clock)
    try:
        start = time.monotonic()
        time.sleep(2.0)
        ticks = [m.clock.to_sec() for m in clock.since(start)]
    finally:
        clock.close()
    wall_s = time.monotonic() - start
    assert len(ticks) > 100 and all(b > a for a, b in zip(ticks, ticks[1:]))
    factor = (ticks[-1] - ticks[0]) / wall_s
    print(f"simulation ran at {factor:.2f}x real time with the node and images")
    assert factor > 0.5
    stamps = [m.header.stamp.to_sec() for m in system.joints.since(start)]
    rate_hz = (len(stamps) - 1) / (stamps[-1] - stamps[0])
    assert rate_hz == pytest.approx(50.0, rel=0.05), "joint states at 50 Hz of simulation time"


def test_location_puts_the_face_within_one_degree_of_the_image_centre(system):
    target = latest_truth(system)["people"][0]["face_centre_m"]
    assert system.set_mode(state="location", location_x=target[0], location_y=target[1],
                           location_z=target[2]).mode_set_success == 1
    time.sleep(0.5)
    stamp = wait_still(system)
    pixels = image_after(system, stamp).pixels
    centre, score = find_face_px(pixels)
    assert score > 0.6, f"the face was not found in the image (best match {score:.2f})"
    miss = angle_from_axis_deg(*centre)
    truth = latest_truth(system)
    print(f"face at {centre} px: {miss:.3f} deg from the optical axis "
          f"(ground truth {truth['people'][0]['angle_from_axis_deg']:.3f} deg)")
    assert miss < 1.0
    assert truth["centre_person"] == "amara"
    assert truth["people"][0]["angle_from_axis_deg"] < 1.0


def test_location_puts_an_object_within_one_degree_of_the_image_centre(system):
    box = SCENARIO.objects[0]
    assert box.shape == "box"
    assert system.set_mode(state="location", location_x=box.position_m[0], location_y=box.position_m[1],
                           location_z=box.position_m[2]).mode_set_success == 1
    time.sleep(0.5)
    stamp = wait_still(system)
    pixels = image_after(system, stamp).pixels
    centre, count = find_colour_px(pixels, box.colour)
    assert count > 200, f"only {count} pixels of the box's colour in the image"
    miss = angle_from_axis_deg(*centre)
    print(f"{box.name} at {centre} px ({count} px): {miss:.3f} deg from the optical axis")
    assert miss < 1.0


def test_face_detector_centroids_agree_with_the_rendered_image(system):
    # Look somewhere else so the face is off-centre, then compare still frames.
    assert system.set_mode(state="location", location_x=3.0, location_y=-0.6, location_z=1.1).mode_set_success == 1
    time.sleep(0.5)
    stamp = wait_still(system)
    pixels = image_after(system, stamp).pixels
    drawn, score = find_face_px(pixels)
    assert score > 0.6, f"the face was not found in the image (best match {score:.2f})"
    assert angle_from_axis_deg(*drawn) > 5.0, "the face should be off-centre for this check"
    start = time.monotonic()
    wait_until(lambda: len(system.faces.since(start)) >= 5, 10, "fewer than 5 face messages")
    reported = [(m.centroids[0].x, m.centroids[0].y) for m in system.faces.since(start)]
    assert all(len(m.centroids) >= 1 for m in system.faces.since(start)), "never an empty message"
    errors = [math.hypot(x - drawn[0], y - drawn[1]) for x, y in reported]
    print(f"face drawn at ({drawn[0]:.1f}, {drawn[1]:.1f}) px; reported {reported[:3]}...; "
          f"max distance {max(errors):.2f} px")
    # The detector reports the index of the pixel holding the box centre (integer pixels): +0.5 px.
    assert all(abs(x + 0.5 - drawn[0]) <= 2.0 and abs(y + 0.5 - drawn[1]) <= 2.0 for x, y in reported)


def test_disabled_leaves_the_head_still(system):
    assert system.set_mode(state="location", location_x=2.0, location_y=1.5, location_z=1.4).mode_set_success == 1
    time.sleep(0.3)
    wait_still(system)
    assert system.set_mode(state="disabled").mode_set_success == 1
    time.sleep(0.3)
    wait_still(system)
    start = time.monotonic()
    time.sleep(1.5)
    window = [head_of(m) for m in system.joints.since(start)]
    truths = [json.loads(m.data) for m in system.truth.since(start)]
    assert len(window) > 50 and len(truths) > 10
    pitch, yaw = window[0]
    assert max(abs(p - pitch) + abs(y - yaw) for p, y in window) < 1e-6
    heads = {(t["head"]["pitch_deg"], t["head"]["yaw_deg"]) for t in truths}
    assert len(heads) == 1, heads
    assert {(m.state, m.value) for m in system.status.since(start)} == {("disabled", 0)}


def test_ground_truth_log_has_a_line_per_message(system):
    lines = system.log.read_text().splitlines()
    assert len(lines) > 20
    first, last = json.loads(lines[0]), json.loads(lines[-2])
    assert last["stamp_s"] > first["stamp_s"]
    assert {"robot", "head", "people", "centre_person", "speakers"} <= set(first)
