"""The node's explanation topics over a real master, with the simulated Pepper (``one_person``).

* the debug camera image is published only while someone subscribes, at most at its rate, with
  the focus ring where the core's decision says (its world direction projected with the head pose
  and the heading at the image's capture);
* the events of a scripted scenario (disabled → social → disabled) come in order, and every head
  goal the node sends is bracketed by ``shift_started`` (with the goal's stamp) and ``shift_done``;
* ``verboseMode true`` without a display: one note that the windows are off, nothing fails.
"""

from __future__ import annotations

import math
import re
import time

import numpy as np
import pytest

from conftest import Process, TopicWatcher, overt_attention, wait_until

pytestmark = pytest.mark.ros

RATE_HZ = 5.0


@pytest.fixture(scope="module")
def system(ros_client):
    import rospy
    from geometry_msgs.msg import PointStamped, Pose2D
    from sensor_msgs.msg import JointState
    from std_msgs.msg import String

    from overt_attention.ros.debug_topics import EVENTS_TOPIC, GAZE_TARGET_TOPIC
    from control_msgs.msg import FollowJointTrajectoryActionGoal

    from overt_attention.ros.messages import AttentionEvent, Status, setMode

    rospy.set_param("/use_sim_time", True)
    sim = Process("sim", overt_attention("sim", "one_person", "--real-time-factor", "1.0", "--wait-for-subscribers", "0"))
    truth = TopicWatcher(rospy, "/overtAttention/sim/ground_truth", String)
    wait_until(lambda: truth.latest() is not None, 30, "the simulator published no ground truth")
    node = Process("node", overt_attention("node", "_platform:=simulator", "_verboseMode:=true"), DISPLAY="",
                   WAYLAND_DISPLAY="")

    class System:
        pass

    s = System()
    s.sim, s.node, s.truth = sim, node, truth
    s.events = TopicWatcher(rospy, EVENTS_TOPIC, AttentionEvent)
    s.goals = TopicWatcher(rospy, "/pepper_dcm/Head_controller/follow_joint_trajectory/goal",
                           FollowJointTrajectoryActionGoal)
    s.joints = TopicWatcher(rospy, "/joint_states", JointState)
    s.pose = TopicWatcher(rospy, "/robotLocalization/pose", Pose2D)
    s.gaze = TopicWatcher(rospy, GAZE_TARGET_TOPIC, PointStamped)
    s.status = TopicWatcher(rospy, "/overtAttention/mode", Status)
    rospy.wait_for_service("/overtAttention/set_mode", timeout=30)
    s.set_mode = rospy.ServiceProxy("/overtAttention/set_mode", setMode, persistent=True)
    wait_until(lambda: s.status.latest() is not None and s.events.subscriber.get_num_connections() > 0, 30,
               "the node is not up")
    s.camera_received = None
    yield s
    s.set_mode.close()
    for watcher in (s.events, s.goals, s.joints, s.pose, s.gaze, s.status, truth):
        watcher.close()
    node.stop()
    sim.stop()
    rospy.set_param("/use_sim_time", False)


def _mode(system, state: str) -> None:
    assert system.set_mode(state=state).mode_set_success == 1


def _sim_now(system) -> float:
    return system.joints.latest().header.stamp.to_sec()


def test_events_in_order_and_every_head_goal_bracketed(system):
    start = time.monotonic()
    _mode(system, "social")
    time.sleep(4.0)
    _mode(system, "disabled")
    time.sleep(3.0)
    events = system.events.since(start)
    goals = system.goals.since(start)
    kinds = [e.kind for e in events]
    modes = [e.mode for e in events if e.kind == "mode_changed"]
    assert modes == ["social", "disabled"], kinds
    # social engages the person (one_person's face label is "1") before its first shift toward them
    social_events = [e for e in events if e.mode == "social"]
    first_target = next(i for i, e in enumerate(social_events) if e.kind == "target_changed")
    first_shift = next(i for i, e in enumerate(social_events) if e.kind == "shift_started")
    assert first_target < first_shift and social_events[first_target].target_id == "face 1"
    assert social_events[first_target].score > 0.0 and social_events[first_shift].target_id == "face 1"
    assert len(goals) >= 2  # to the person, and back to the centre
    shifts = [e for e in events if e.kind in ("shift_started", "shift_done")]
    assert [e.kind for e in shifts] == ["shift_started", "shift_done"] * (len(shifts) // 2), [e.kind for e in shifts]
    started = [e for e in shifts if e.kind == "shift_started"]
    assert len(started) == len(goals)
    for goal, event in zip(goals, started):
        assert abs(goal.goal.trajectory.header.stamp.to_sec() - event.header.stamp.to_sec()) < 1e-6
        final = goal.goal.trajectory.points[-1].positions
        names = list(goal.goal.trajectory.joint_names)
        yaw = math.degrees(final[names.index("HeadYaw")])
        assert f"yaw {yaw:.1f} deg" in event.reason, event.reason
    # the social goal's event comes after social's mode change, the centring's after disabled's
    index = {id(e): i for i, e in enumerate(events)}
    disabled_at = next(i for i, e in enumerate(events) if e.kind == "mode_changed" and e.mode == "disabled")
    assert index[id(started[0])] < disabled_at < index[id(started[-1])]
    assert started[0].mode == "social" and started[-1].mode == "disabled"
    for event in started:
        assert abs(math.hypot(event.direction.x, event.direction.y, event.direction.z) - 1.0) < 1e-6
        assert event.header.frame_id == "map"


def _green_centre(pixels: np.ndarray):
    from overt_attention.explanation.debug_images import FOCUS_RGB

    rows, cols = np.nonzero(np.all(pixels == FOCUS_RGB, axis=2))
    if rows.size < 20:
        return None
    return float(np.median(cols)) + 0.5, float(np.median(rows)) + 0.5


def _closest(watcher_messages, stamp_s):
    return min(watcher_messages, key=lambda m: abs(m.header.stamp.to_sec() - stamp_s)) if watcher_messages else None


def test_debug_camera_only_with_a_subscriber_at_its_rate_with_the_focus_where_the_core_says(system, ros_client):
    rospy = ros_client
    from sensor_msgs.msg import Image

    from overt_attention.explanation.explain import camera_angles_of
    from overt_attention.perception.geometry import CAMERAS, CameraModel
    from overt_attention.ros import conversions as conv
    from overt_attention.ros.debug_topics import CAMERA_IMAGE_TOPIC
    from overt_attention.types import HeadPose

    _mode(system, "social")
    wait_until(lambda: any(e.kind == "shift_done" and e.mode == "social" for e in system.events.since(time.monotonic() - 5)),
               20, "social mode made no shift")
    time.sleep(1.0)
    camera = TopicWatcher(rospy, CAMERA_IMAGE_TOPIC, Image)
    try:
        wait_until(lambda: camera.latest() is not None, 20, "no debug camera image with a subscriber")
        window_start = time.monotonic()
        time.sleep(4.0)
        received = camera.since(window_start)
    finally:
        camera.close()
        total = len(camera.messages)
    stamps = [m.header.stamp.to_sec() for m in received]
    rate = (len(stamps) - 1) / (stamps[-1] - stamps[0])
    print(f"debug camera: {len(received)} images in 4 s, {rate:.2f} Hz by their stamps")
    assert 2.5 <= rate <= RATE_HZ * 1.15
    # the focus ring is where the core's latest decision points, seen from the head at the image's capture
    shift = [e for e in system.events.since(0) if e.kind == "shift_started" and e.mode == "social"][-1]
    direction = (shift.direction.x, shift.direction.y, shift.direction.z)
    checked = 0
    for msg in received[-5:]:
        frame = conv.image_from_msg(msg, 0.0)
        centre = _green_centre(frame.pixels)
        assert centre is not None, "no focus ring drawn"
        joint = _closest(system.joints.since(0), frame.stamp_s)
        names = list(joint.name)
        head = HeadPose(joint.position[names.index("HeadPitch")], joint.position[names.index("HeadYaw")])
        heading = math.radians(system.pose.latest().theta)  # the base does not turn here
        model = CameraModel.for_camera(CAMERAS["FrontCamera"], frame.width_px, frame.height_px)
        expected = model.angles_to_pixel(*camera_angles_of(direction, head, heading))
        assert math.hypot(centre[0] - expected[0], centre[1] - expected[1]) < 4.0, (centre, expected)
        checked += 1
    assert checked == 5
    system.camera_received = total
    import cv2

    from conftest import BUILD

    (BUILD / "test-artifacts").mkdir(parents=True, exist_ok=True)
    cv2.imwrite(str(BUILD / "test-artifacts" / "debug_camera.png"), cv2.cvtColor(frame.pixels, cv2.COLOR_RGB2BGR))


def test_scanning_publishes_its_maps_with_attended_places_marked(system, ros_client):
    rospy = ros_client
    from sensor_msgs.msg import Image

    from overt_attention.explanation.debug_images import HABITUATION_RGB, INHIBITED_RGB
    from overt_attention.ros import conversions as conv
    from overt_attention.ros.debug_topics import ATTENTION_IMAGE_TOPIC, SALIENCY_IMAGE_TOPIC

    start = time.monotonic()
    _mode(system, "scanning")
    saliency = TopicWatcher(rospy, SALIENCY_IMAGE_TOPIC, Image)
    attention = TopicWatcher(rospy, ATTENTION_IMAGE_TOPIC, Image)
    try:
        def marked() -> bool:
            latest = attention.latest()
            if latest is None:
                return False
            pixels = conv.image_from_msg(latest, 0.0).pixels.astype(int)
            tinted = [np.all(np.abs(pixels - np.array(colour)) < 90, axis=2).sum() for colour in (HABITUATION_RGB,
                                                                                                 INHIBITED_RGB)]
            return max(tinted) > 100

        wait_until(marked, 30, "the attention map never showed an attended place")
        assert saliency.latest() is not None
        shown = conv.image_from_msg(saliency.latest(), 0.0).pixels
        assert shown.shape[1] >= 320 and shown.std() > 5.0  # a map, scaled up, not a flat picture
        import cv2

        from conftest import BUILD

        (BUILD / "test-artifacts").mkdir(parents=True, exist_ok=True)
        for name, watcher in (("saliency", saliency), ("attention", attention)):
            pixels = conv.image_from_msg(watcher.latest(), 0.0).pixels
            cv2.imwrite(str(BUILD / "test-artifacts" / f"debug_{name}.png"), cv2.cvtColor(pixels, cv2.COLOR_RGB2BGR))
        shifts = [e for e in system.events.since(start) if e.kind == "target_changed" and e.mode == "scanning"]
        assert shifts and shifts[-1].score > 0.0 and shifts[-1].runner_up_id
    finally:
        saliency.close()
        attention.close()
        _mode(system, "disabled")


def test_verbose_without_a_display_notes_it_once_and_runs(system):
    log = system.node.log()
    assert log.count("no display (DISPLAY is not set)") == 1, log[-3000:]
    assert system.node.popen.poll() is None
    assert re.search(r"social \| .*head -> pitch", log), "no verbose decision line"


def test_zz_nothing_published_without_a_subscriber(system):
    """Run last: stops the node and compares what it published with what the one subscriber got."""
    assert system.camera_received is not None, "the debug camera test did not run"
    time.sleep(2.0)  # nobody subscribes now: nothing more may be published
    assert system.node.stop() == 0
    log = system.node.log()
    match = re.search(r"debug images published: /overtAttention/debug/camera (\d+), "
                      r"/overtAttention/debug/saliency (\d+), /overtAttention/debug/attention (\d+); (\d+) events", log)
    assert match, log[-3000:]
    published = int(match.group(1))
    assert system.camera_received <= published <= system.camera_received + 2
    assert int(match.group(4)) >= 6
