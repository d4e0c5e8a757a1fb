"""The simulator's start over a real master: it waits for its subscribers, and they miss nothing.

rospy drops what a publisher sends before a subscriber's connection is made, and connections are
made in the background after both sides registered. The simulator therefore starts its scenario
only once joint states, pose, faces and sound each have a subscriber (``--wait-for-subscribers``).
The first messages received are compared with those of the same scenario and seed run in-process.
"""

from __future__ import annotations

import math
import time

import pytest

from overt_attention.ros import conversions as conv
from overt_attention.sim.world import SimWorld

from conftest import Process, TopicWatcher, overt_attention, wait_until

pytestmark = pytest.mark.ros

SCENARIO = "group_of_three"  # kofi speaks from 1.0 s
STEP_S = 0.005


def first_percepts_in_process(until_s: float):
    """The first face frame and the first sound direction of the scenario (seed 0), in-process."""
    world = SimWorld.from_scenario(SCENARIO, seed=0)
    try:
        faces = sound = None
        for k in range(1, int(round(until_s / STEP_S)) + 1):
            t = k * STEP_S
            world.step(t)
            faces = faces or next(iter(world.poll_faces(t)), None)
            sound = sound or next(iter(world.poll_sound(t)), None)
            if faces is not None and sound is not None:
                return faces, sound
    finally:
        world.close()
    raise AssertionError(f"{SCENARIO} gave no face frame and sound within {until_s} s")


@pytest.fixture
def sim_time(ros_client):
    ros_client.set_param("/use_sim_time", True)
    yield
    ros_client.set_param("/use_sim_time", False)


def test_the_scenario_starts_when_subscribed_and_the_first_messages_arrive(ros_client, sim_time):
    from rosgraph_msgs.msg import Clock
    from geometry_msgs.msg import Pose2D
    from sensor_msgs.msg import JointState
    from std_msgs.msg import Float32

    from overt_attention.ros.messages import face_detection_msg_file

    expected_faces, expected_sound = first_percepts_in_process(3.0)
    clock = TopicWatcher(ros_client, "/clock", Clock)
    sim = Process("sim-start", overt_attention("sim", SCENARIO, "--real-time-factor", "2", "--sound-sign", "1",
                                               "--wait-for-subscribers", "60", "--duration-s", "3"))
    watchers = []
    try:
        wait_until(lambda: "waiting up to 60 s for subscribers" in sim.log() or sim.popen.poll() is not None, 30,
                   "the simulator did not start")
        time.sleep(1.5)
        assert clock.latest() is None, "the simulator started its scenario with nobody subscribed"
        assert sim.popen.poll() is None, sim.log()
        joints = TopicWatcher(ros_client, "/joint_states", JointState)
        pose = TopicWatcher(ros_client, "/robotLocalization/pose", Pose2D)
        faces = TopicWatcher(ros_client, "/faceDetection/data", face_detection_msg_file)
        sound = TopicWatcher(ros_client, "/soundDetection/direction", Float32)
        watchers = [joints, pose, faces, sound]
        wait_until(lambda: sim.popen.poll() is not None, 60, "the simulator did not finish its 3 s")
        assert sim.popen.returncode == 0, sim.log()
        assert "every sensor topic has a subscriber; starting the scenario" in sim.log()
        # Nothing lost at the start: the first joint state is the first of the scenario (50 Hz) ...
        first_joint_s = joints.since(0.0)[0].header.stamp.to_sec()
        assert first_joint_s <= 0.02 + 1e-6, f"the first joint state received is of {first_joint_s:.3f} s"
        assert pose.latest() is not None
        # ... and the first face message and the first voice are those the scenario produced first.
        first_faces = faces.since(0.0)[0]
        assert [c.x for c in first_faces.centroids] == pytest.approx([f.x_px for f in expected_faces.faces], abs=1e-3)
        first_voice_deg = sound.since(0.0)[0].data
        assert first_voice_deg == pytest.approx(conv.sound_to_msg(expected_sound, sign=1).data, abs=1e-3)
    finally:
        for watcher in [clock] + watchers:
            watcher.close()
        sim.stop()


def test_a_bad_wait_is_refused_before_anything_starts():
    sim = Process("sim-bad-wait", overt_attention("sim", SCENARIO, "--wait-for-subscribers", "-1"))
    code = sim.popen.wait(60)
    assert code == 1
    assert "--wait-for-subscribers must be a finite number of seconds >= 0; got -1.0" in sim.log()
    sim.stop()
