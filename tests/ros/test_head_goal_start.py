"""When a head goal starts: at its header stamp (``headGoalStart planned``) or on arrival (stamp zero).

The node stamps each goal with the time it was planned. A goal that arrives late (a loaded
machine, a slow network) then joins the motion it replaces at the right point instead of
starting from its first point, which lies in the past by then. The stand-in robot's action
server (the simulator's too) honours the stamp as a joint trajectory controller does: points in
the past are dropped and the head goes on from where the running goal has it.
"""

from __future__ import annotations

import time

import pytest

from overt_attention.settings.config import DEFAULT_CONFIG_PATH, load_config
from overt_attention.ros import conversions as conv
from overt_attention.types import HeadTrajectory, TrajectoryPoint

from conftest import Process, TopicWatcher, head_of, overt_attention, settled, wait_until

pytestmark = pytest.mark.ros

HEAD_ACTION = load_config(DEFAULT_CONFIG_PATH).topics.head
RAMP_S = 1.0
YAW_END_RAD = 0.5
STAMP_AGE_S = 0.5


def test_conversions_stamp_the_planned_start():
    import rospy

    trajectory = HeadTrajectory(12.25, (TrajectoryPoint(0.0, -0.2, 0.0), TrajectoryPoint(0.4, -0.2, 0.3)))
    stamped = conv.trajectory_goal_to_msg(trajectory)
    assert stamped.trajectory.header.stamp == rospy.Time.from_sec(12.25)
    assert conv.goal_start_s(stamped, 99.0) == pytest.approx(12.25, abs=1e-9)
    on_arrival = conv.trajectory_goal_to_msg(trajectory, stamped=False)
    assert on_arrival.trajectory.header.stamp.is_zero()
    assert conv.goal_start_s(on_arrival, 99.0) == 99.0
    back = conv.trajectory_from_goal_msg(stamped, conv.goal_start_s(stamped, 99.0))
    assert back.start_s == pytest.approx(12.25, abs=1e-9)
    assert [p.time_from_start_s for p in back.points] == [0.0, 0.4]


@pytest.fixture(scope="module")
def head(ros_client):
    """The stand-in robot and an action client of its head."""
    import actionlib
    from control_msgs.msg import FollowJointTrajectoryAction
    from sensor_msgs.msg import JointState

    robot = Process("standin-robot", overt_attention("standin-robot"))
    joints = TopicWatcher(ros_client, "/joint_states", JointState)
    client = actionlib.SimpleActionClient(HEAD_ACTION, FollowJointTrajectoryAction)
    try:
        assert client.wait_for_server(ros_client.Duration(20.0)), "no head action server\n" + robot.log()
        wait_until(lambda: joints.latest() is not None, 20, "no joint states")
        yield client, joints
    finally:
        joints.close()
        robot.stop()


def ramp(start_s: float, yaw_start_rad: float, yaw_end_rad: float) -> HeadTrajectory:
    """A linear ramp of the yaw over RAMP_S (position-only points) from ``start_s``."""
    return HeadTrajectory(start_s, (TrajectoryPoint(0.0, -0.2, yaw_start_rad), TrajectoryPoint(RAMP_S, -0.2, yaw_end_rad)))


def run_ramp(rospy, client, joints, stamp_age_s):
    """Send a ramp from the head's yaw to YAW_END_RAD stamped ``stamp_age_s`` ago (None: stamp zero);
    returns (seconds until the result, how far the yaw moved in the first 0.1 s)."""
    wait_until(lambda: settled(joints), 10, "the head did not come to rest")
    _, yaw_now = head_of(joints.latest())
    target = YAW_END_RAD if yaw_now < YAW_END_RAD / 2 else 0.0
    now_s = rospy.get_time()
    trajectory = ramp(now_s - (stamp_age_s or 0.0), yaw_now, target)
    sent = time.monotonic()
    client.send_goal(conv.trajectory_goal_to_msg(trajectory, stamped=stamp_age_s is not None))
    time.sleep(0.1)
    _, yaw_early = head_of(joints.latest())
    assert client.wait_for_result(rospy.Duration(5.0))
    elapsed = time.monotonic() - sent
    _, yaw_end = head_of(joints.latest())
    assert yaw_end == pytest.approx(target, abs=1e-3)
    return elapsed, abs(yaw_early - yaw_now)


def test_a_goal_stamped_in_the_past_starts_at_its_stamp(ros_client, head):
    client, joints = head
    elapsed, moved = run_ramp(ros_client, client, joints, STAMP_AGE_S)
    print(f"stamped {STAMP_AGE_S} s ago: done after {elapsed:.2f} s, yaw moved {moved:.3f} rad in the first 0.1 s")
    # The ramp's first half lies in the past: the head covers the second half's distance
    # (from where it is) in the remaining RAMP_S - STAMP_AGE_S, and the goal ends that much sooner.
    assert RAMP_S - STAMP_AGE_S - 0.05 <= elapsed <= RAMP_S - 0.2
    assert moved >= YAW_END_RAD * (0.1 - 0.03) / (RAMP_S - STAMP_AGE_S)  # twice the on-arrival pace


def test_a_goal_with_stamp_zero_starts_on_arrival(ros_client, head):
    client, joints = head
    elapsed, moved = run_ramp(ros_client, client, joints, None)
    print(f"stamp zero: done after {elapsed:.2f} s, yaw moved {moved:.3f} rad in the first 0.1 s")
    assert elapsed >= RAMP_S
    assert moved <= YAW_END_RAD * (0.1 + 0.05) / RAMP_S  # the ramp runs from its first point

