"""The camera is received only while something needs it: the debug camera view, the images' size.

Social mode with a fixed ``faceImageSize`` needs no camera images, so the node does not receive
them; someone who opens the debug camera view (rqt_image_view, the live view) must still see the
camera. The node subscribes to the camera while the view has a subscriber and drops it again once
nobody watches (after ``CAMERA_RELEASE_S``), over a real master with the simulated Pepper.
"""

from __future__ import annotations

import contextlib
import math
import os
import time
import xmlrpc.client

import numpy as np
import pytest

from conftest import Process, TopicWatcher, overt_attention, wait_until

pytestmark = pytest.mark.ros

NODE = "/overtAttention"


def _camera_topic() -> str:
    from overt_attention.settings.config import DEFAULT_CONFIG_PATH, load_config

    return load_config(DEFAULT_CONFIG_PATH, {"platform": "simulator"}).topics.camera


def _node_receives(topic: str) -> bool:
    _, subscribers, _ = xmlrpc.client.ServerProxy(os.environ["ROS_MASTER_URI"]).getSystemState("/test")[2]
    return any(name == topic and NODE in nodes for name, nodes in subscribers)


@contextlib.contextmanager
def _social(rospy, *node_params: str):
    """The simulator's one_person and the node in social mode; its private parameters deleted after."""
    from std_msgs.msg import String

    from overt_attention.ros.messages import setMode

    rospy.set_param("/use_sim_time", True)
    sim = Process("sim", overt_attention("sim", "one_person", "--real-time-factor", "1.0", "--wait-for-subscribers", "0"))
    truth = TopicWatcher(rospy, "/overtAttention/sim/ground_truth", String)
    node = None
    try:
        wait_until(lambda: truth.latest() is not None, 30, "the simulator published no ground truth")
        node = Process("node", overt_attention("node", "_platform:=simulator", *node_params))
        rospy.wait_for_service(f"{NODE}/set_mode", timeout=30)
        assert rospy.ServiceProxy(f"{NODE}/set_mode", setMode)(state="social").mode_set_success == 1
        yield
    finally:
        truth.close()
        if node is not None:
            assert node.stop() == 0, node.log()
        sim.stop()
        for key in ("platform", "faceImageSize"):  # private parameters outlive the node on the master
            if rospy.has_param(f"{NODE}/{key}"):
                rospy.delete_param(f"{NODE}/{key}")
        rospy.set_param("/use_sim_time", False)


@pytest.fixture
def social_without_camera(ros_client):
    # one_person's camera is 320 x 240: the faces' size is that, fixed, so social reads no image.
    with _social(ros_client, "_faceImageSize:=320x240"):
        yield ros_client


def test_the_camera_is_received_while_the_debug_view_is_watched(social_without_camera):
    rospy = social_without_camera
    from sensor_msgs.msg import Image

    from overt_attention.ros import conversions as conv
    from overt_attention.ros.debug_topics import CAMERA_IMAGE_TOPIC

    camera_topic = _camera_topic()
    time.sleep(3.0)  # social for longer than the release time: nothing reads images
    assert not _node_receives(camera_topic)
    view = TopicWatcher(rospy, CAMERA_IMAGE_TOPIC, Image)
    try:
        wait_until(lambda: view.latest() is not None, 20, "no debug camera image while the view is watched")
        assert _node_receives(camera_topic)
        frame = conv.image_from_msg(view.latest(), 0.0)
        assert (frame.width_px, frame.height_px) == (320, 240)
        assert float(np.std(frame.pixels)) > 5.0  # the room, not a blank image
    finally:
        view.close()
    wait_until(lambda: not _node_receives(camera_topic), 10, "the camera was kept after the view was closed")


def test_faces_sized_by_the_camera_need_an_image_only_now_and_then(ros_client):
    """With ``faceImageSize camera`` social needs the images' size, not their pixels: the node takes
    images until it has one, then drops the camera, and the faces keep that size (the head stays
    on the person; read with the camera's nominal 640 x 480 instead, one_person's 320 x 240 face
    would seem far to the left)."""
    rospy = ros_client
    from sensor_msgs.msg import JointState

    camera_topic = _camera_topic()
    with _social(rospy):
        joints = TopicWatcher(rospy, "/joint_states", JointState)
        try:
            wait_until(lambda: _node_receives(camera_topic), 15, "social never took the camera for its size")
            wait_until(lambda: not _node_receives(camera_topic), 15, "the camera was kept in social")
            released = time.monotonic()
            time.sleep(5.0)
            yaws = [math.degrees(m.position[list(m.name).index("HeadYaw")]) for m in joints.since(released)]
        finally:
            joints.close()
        assert not _node_receives(camera_topic)
    person_deg = math.degrees(math.atan2(0.3, 2.0))  # one_person: amara 2 m ahead, 0.3 m to the left
    assert len(yaws) > 50
    assert max(abs(yaw - person_deg) for yaw in yaws) < 4.0, (min(yaws), max(yaws))
