"""A head goal the node planned while no head action server was there starts on its arrival.

Its planned start (the header stamp) has passed by the time the server appears: the node sends it
with stamp zero once it has been kept longer than ``PENDING_GOAL_MAX_AGE_S``. The server here is
the test's own, started late, so that nothing else answers the node first.
"""

from __future__ import annotations

import math
import time

import pytest

from overt_attention.settings.config import DEFAULT_CONFIG_PATH, load_config

from conftest import Process, overt_attention, wait_until

pytestmark = pytest.mark.ros

HEAD_ACTION = load_config(DEFAULT_CONFIG_PATH).topics.head


def test_a_goal_kept_for_a_late_action_server_is_sent_to_start_on_arrival(ros_client):
    """The node plans while no head server is there; the goal it kept starts on arrival."""
    import actionlib
    from control_msgs.msg import FollowJointTrajectoryAction
    from geometry_msgs.msg import Pose2D
    from sensor_msgs.msg import JointState

    from conftest import TopicWatcher
    from overt_attention.ros.debug_topics import EVENTS_TOPIC
    from overt_attention.ros.messages import AttentionEvent

    node = Process("node-late-server", overt_attention("node"))
    events = TopicWatcher(ros_client, EVENTS_TOPIC, AttentionEvent)
    joints = ros_client.Publisher("/joint_states", JointState, queue_size=10)
    pose = ros_client.Publisher("/robotLocalization/pose", Pose2D, queue_size=10)
    received = []
    server = None
    try:
        ros_client.wait_for_service("/overtAttention/set_mode", timeout=30)
        from overt_attention.ros.messages import setMode

        set_mode = ros_client.ServiceProxy("/overtAttention/set_mode", setMode)

        def publish_inputs() -> None:
            joints.publish(JointState(name=["HeadPitch", "HeadYaw"], position=[-0.2, 0.0], velocity=[0.0, 0.0]))
            pose.publish(Pose2D(0.0, 0.0, 0.0))

        assert set_mode("location", 3.0, 1.0, 1.2).mode_set_success == 1
        deadline = time.monotonic() + 20
        while not any(e.kind == "shift_started" for e in events.since(0)):  # the location goal is planned
            assert time.monotonic() < deadline, "the node planned nothing\n" + node.log()
            publish_inputs()
            time.sleep(0.05)
        # No more joint states: the node does not re-plan from a measurement, and the goal it
        # keeps grows older than PENDING_GOAL_MAX_AGE_S.
        time.sleep(0.5)

        def on_goal(handle) -> None:
            received.append((ros_client.get_time(), handle.get_goal()))
            handle.set_accepted()
            handle.set_succeeded()

        server = actionlib.ActionServer(HEAD_ACTION, FollowJointTrajectoryAction, on_goal, auto_start=False)
        server.start()
        try:
            wait_until(lambda: bool(received), 20, "the kept goal never came")
        except AssertionError as error:
            raise AssertionError(f"{error}; the node's log:\n{node.log()}") from None
        arrived_s, goal = received[0]
        stamp = goal.trajectory.header.stamp
        assert stamp.is_zero(), f"stamp {stamp.to_sec():.3f} s for a goal that arrived at {arrived_s:.3f} s"
        assert goal.trajectory.points[-1].positions[1] == pytest.approx(math.atan2(1.0, 3.0), abs=0.02)
        assert len(received) == 1, "one goal: the one kept"
    finally:
        if server is not None:
            server.stop()
        joints.unregister()
        pose.unregister()
        events.close()
        code = node.stop()
    assert code == 0, node.log()
