"""Finding each traced tick's inputs in a recording, when several messages share one arrival time.

A simulator whose clock lags behind its messages delivers several joint states at one ROS time;
the node stores each in turn and may tick between them, so two ticks can hold inputs with the same
arrival but different header stamps. Each tick must get the message it traced, not the one found
for the tick before.
"""

from __future__ import annotations

import conftest  # noqa: F401  (the generated message types on the path)
import rospy
from sensor_msgs.msg import JointState

from overt_attention.settings.config import DEFAULT_CONFIG_PATH, load_config
from overt_attention.runtime.offline import TracedTick
from overt_attention.ros.replay import Converter
from overt_attention.ros.tick_trace import TICKS_TOPIC, trace_to_msg
from overt_attention.ros.traced_inputs import MatchReport, traced_ticks


class ListBag:
    """The part of a rosbag the reader uses: messages in time order and the topics held."""

    def __init__(self, items):
        self.items = items

    def read_messages(self, topics=None):
        for topic, msg, t_s in self.items:
            if topics is None or topic in topics:
                yield topic, msg, rospy.Time.from_sec(t_s)


def joint_state(stamp_s: float, yaw_rad: float) -> JointState:
    msg = JointState(name=["HeadPitch", "HeadYaw"], position=[-0.2, yaw_rad], velocity=[0.0, 0.0])
    msg.header.stamp = rospy.Time.from_sec(stamp_s)
    return msg


def tick(now_s: float, arrival_s: float, header_stamp_s: float) -> TracedTick:
    """A trace as the node writes it: the header stamp as the message's ``to_sec()`` gives it."""
    stamp_s = rospy.Time.from_sec(header_stamp_s).to_sec()
    return TracedTick(now_s, 1, "social", (0.0, 0.0, 0.0), False, {"JointStates": arrival_s},
                      {"JointStates": stamp_s}, {})


def test_ticks_with_one_arrival_time_get_the_messages_they_traced():
    config = load_config(DEFAULT_CONFIG_PATH)
    topic = config.topics.joint_states
    stamps_s, yaws_rad = (4.74, 4.76, 4.78, 4.80), (0.07, 0.10, 0.13, 0.15)
    # Three joint states reach the node (and the recorder) at 4.73 s; the node ticks after the
    # second and after the third, then once more after the fourth at 4.795 s.
    items = [(topic, joint_state(s, y), 4.73 if s < 4.79 else 4.795) for s, y in zip(stamps_s, yaws_rad)]
    traced = [tick(4.73, 4.73, 4.76), tick(4.73, 4.73, 4.78), tick(4.795, 4.795, 4.80)]
    items[2:2] = [(TICKS_TOPIC, trace_to_msg(traced[0]), 4.73)]
    items[4:4] = [(TICKS_TOPIC, trace_to_msg(traced[1]), 4.73)]
    items.append((TICKS_TOPIC, trace_to_msg(traced[2]), 4.795))
    report = MatchReport()
    found = list(traced_ticks(ListBag(items), Converter(config), report))
    held = [(round(t.now_s, 3), values["JointStates"].stamp_s, values["JointStates"].yaw_rad) for t, values in found]
    assert [(now, round(stamp, 3)) for now, stamp, _ in held] == [(4.73, 4.76), (4.73, 4.78), (4.795, 4.80)]
    assert [yaw for _, _, yaw in held] == [0.10, 0.13, 0.15]
    assert report.identified == report.inputs == 3 and report.unmatched == 0
    assert report.missing_total == 0


def test_an_input_the_recorder_never_got_is_reported_missing_and_the_nearest_stands_in():
    config = load_config(DEFAULT_CONFIG_PATH)
    topic = config.topics.joint_states
    # The node got joint states stamped 1.00, 1.30 and 1.40 s; the recorder only the first and the last.
    items = [(topic, joint_state(1.00, 0.1), 1.001), (topic, joint_state(1.40, 0.3), 1.401)]
    traced = [tick(1.5, 1.001, 1.00), tick(1.5, 1.301, 1.30), tick(1.5, 1.401, 1.40)]
    items += [(TICKS_TOPIC, trace_to_msg(t), 1.5) for t in traced]
    report = MatchReport()
    found = list(traced_ticks(ListBag(items), Converter(config), report))
    assert [round(values["JointStates"].stamp_s, 3) for _, values in found] == [1.00, 1.40, 1.40]
    assert report.inputs == 3 and report.identified == 2 and report.missing == {"JointStates": 1}
    assert "1 missing from the recording (JointStates 1)" in report.describe()


def test_every_input_is_counted_once_an_untraced_one_as_stored_before_the_trace():
    config = load_config(DEFAULT_CONFIG_PATH)
    topic = config.topics.joint_states
    # The second tick's joint state has no stamp and no checksum in the trace (the node stored it
    # before the trace had its subscriber): the nearest stands in, counted as untraced.
    items = [(topic, joint_state(1.00, 0.1), 1.001), (topic, joint_state(1.40, 0.3), 1.401)]
    traced = [tick(1.5, 1.001, 1.00), TracedTick(1.5, 1, "social", (0.0, 0.0, 0.0), False,
                                                 {"JointStates": 1.39}, {}, {})]
    items += [(TICKS_TOPIC, trace_to_msg(t), 1.5) for t in traced]
    report = MatchReport()
    found = list(traced_ticks(ListBag(items), Converter(config), report))
    assert [round(values["JointStates"].stamp_s, 3) for _, values in found] == [1.00, 1.40]
    assert (report.inputs, report.identified, report.untraced, report.missing_total) == (2, 1, 1, 0)
    assert report.identified + report.before_recording + report.untraced + report.missing_total == report.inputs
    assert "1 stored before the trace began" in report.describe()
