"""A session recorded in the simulator replays through the core offline with the same decisions.

The simulator (``social_quiet_group``: three people, nobody speaks, habituation moves social
attention from one to the next every couple of seconds), the node and ``overt-attention record``
run on simulation time; social mode is requested over the service. The bag is then replayed with
``overt-attention replay`` (the command a user runs) and in process.

The recording holds the node's tick trace, so the replay steps the core at the node's own ticks
with the inputs each one held: every decision must be the node's, whatever the load on the machine
moved the node's ticks by. The ``target_changed`` events must be the node's (recorded on
``/overtAttention/events``), each at the same time (to the nanosecond rounding of a message
stamp), and every head goal the node sent must be the replay's, at the same time with the same
final angles. A replay without the trace (a recording of an older node) is checked to run, to be
deterministic and to move attention among the same people.
"""

from __future__ import annotations

import re
import subprocess
import time

import pytest

from conftest import Process, TopicWatcher, child_env, overt_attention, wait_until

pytestmark = pytest.mark.ros

RECORD_S = 14.0
SCENARIO = "social_quiet_group"


#: Times in a message stamp are whole nanoseconds; a replayed decision is at the node's tick time.
STAMP_TOLERANCE_S = 1e-6
#: The goals' angles are float64 on the wire: the same decision gives the same numbers.
ANGLE_TOLERANCE_RAD = 1e-9


@pytest.fixture(scope="module")
def recording(ros_client, tmp_path_factory):
    import rospy
    from std_msgs.msg import String

    from overt_attention.ros.messages import Status, setMode

    bag_path = tmp_path_factory.mktemp("bag") / f"{SCENARIO}.bag"
    rospy.set_param("/use_sim_time", True)
    sim = Process("sim", overt_attention("sim", SCENARIO, "--real-time-factor", "1.0", "--wait-for-subscribers", "0"))
    truth = TopicWatcher(rospy, "/overtAttention/sim/ground_truth", String)
    try:
        wait_until(lambda: truth.latest() is not None, 30, "the simulator published no ground truth")
        recorder = Process("record", overt_attention("record", "-o", str(bag_path), "--platform", "simulator",
                                                     "--duration", str(RECORD_S)))
        wait_until(lambda: "recording" in recorder.log(), 30, "the recorder did not start")
        node = Process("node", overt_attention("node", "_platform:=simulator"))
        status = TopicWatcher(rospy, "/overtAttention/mode", Status)
        rospy.wait_for_service("/overtAttention/set_mode", timeout=30)
        wait_until(lambda: status.latest() is not None, 30, "the node published no status")
        time.sleep(1.0)
        assert rospy.ServiceProxy("/overtAttention/set_mode", setMode)(state="social").mode_set_success == 1
        wait_until(lambda: recorder.popen.poll() is not None, RECORD_S * 3 + 30, "the recording did not end")
        assert recorder.stop() == 0, recorder.log()
        assert node.stop() == 0, node.log()
        status.close()
    finally:
        truth.close()
        sim.stop()
        rospy.set_param("/use_sim_time", False)
    return bag_path, recorder.log()


def test_the_recording_holds_inputs_and_outputs(recording):
    import rosbag

    bag_path, log = recording
    with rosbag.Bag(str(bag_path)) as bag:
        counts = {topic: info.message_count for topic, info in bag.get_type_and_topic_info().topics.items()}
    assert counts.get("/joint_states", 0) > 30 * RECORD_S * 0.5
    assert counts.get("/faceDetection/data", 0) > 20
    assert counts.get("/overtAttention/mode", 0) >= 2
    assert counts.get("/overtAttention/recorded_parameters", 0) == 2
    assert sum(n for t, n in counts.items() if t.endswith("/goal")) > 3, counts
    assert "wrote" in log


def test_replay_gives_the_same_decisions_faster_than_real_time(recording):
    import rosbag

    from overt_attention.runtime.offline import compare_targets
    from overt_attention.ros.replay import (
        compare_head_goals, recorded_config, recorded_head_goals, recorded_target_changes, replay,
        replayed_target_changes,
    )
    from overt_attention.ros.traced_inputs import MatchReport

    bag_path, _ = recording
    report = MatchReport()
    with rosbag.Bag(str(bag_path)) as bag:
        config = recorded_config(bag, None)
        assert config.platform == "simulator"
        started = time.perf_counter()
        ticks, goals = replay(bag, config, quiet=True, report=report)
        elapsed_s = time.perf_counter() - started
        recorded = recorded_head_goals(bag, config)
        recorded_targets = recorded_target_changes(bag)
        length_s = bag.get_end_time() - bag.get_start_time()
        _, again = replay(bag, config, quiet=True)
    assert again == goals  # deterministic
    print(report.describe())
    assert report.ticks > 10 * RECORD_S * 0.5 and report.unmatched == 0
    # Every input found by its header stamp or checksum, but for one the node may have received
    # before the recorder had subscribed, or stored before the trace had its subscriber (both at
    # the start, in disabled mode), and for one the recorder never got (a publisher's queue drops
    # for a subscriber that falls behind on a loaded machine): rare, and the decisions below must
    # be the node's all the same.
    assert (report.identified + report.before_recording + report.untraced + report.missing_total
            == report.inputs), report.describe()
    assert report.before_recording + report.untraced <= 5
    assert report.missing_total <= max(2, report.inputs // 500)
    targets = replayed_target_changes(ticks)
    same, target_problems = compare_targets(targets, recorded_targets, time_tolerance_s=STAMP_TOLERANCE_S)
    print(f"target changes: recorded {recorded_targets}, replayed {targets}")
    assert len(recorded_targets) >= 4  # habituation moved attention among the three
    assert same == len(recorded_targets) == len(targets), target_problems
    matched, problems = compare_head_goals(goals, recorded, time_tolerance_s=STAMP_TOLERANCE_S,
                                           angle_tolerance_rad=ANGLE_TOLERANCE_RAD)
    print(f"{length_s:.1f} s replayed in {elapsed_s:.2f} s; {len(goals)} replayed goals, {len(recorded)} recorded, "
          f"{matched} the same; {problems[:5]}")
    assert len(recorded) >= len(recorded_targets)
    assert matched == len(recorded) == len(goals), problems
    assert elapsed_s < length_s / 2.0


def test_a_recording_without_the_trace_replays_as_the_node_would_tick(recording, tmp_path):
    import rosbag

    from overt_attention.ros.replay import recorded_config, recorded_target_changes, replay, replayed_target_changes
    from overt_attention.ros.tick_trace import TICKS_TOPIC
    from overt_attention.ros.traced_inputs import MatchReport

    bag_path, _ = recording
    untraced = tmp_path / "untraced.bag"
    with rosbag.Bag(str(bag_path)) as bag, rosbag.Bag(str(untraced), "w") as out:
        for topic, msg, t in bag.read_messages():
            if topic != TICKS_TOPIC:
                out.write(topic, msg, t)
        recorded_people = {target for _, target in recorded_target_changes(bag)}
    report = MatchReport()
    with rosbag.Bag(str(untraced)) as bag:
        config = recorded_config(bag, None)
        ticks, goals = replay(bag, config, quiet=True, report=report)
        _, again = replay(bag, config, quiet=True)
    assert report.ticks == 0 and again == goals
    targets = replayed_target_changes(ticks)
    assert len(targets) >= 4 and {target for _, target in targets} == recorded_people, targets


def test_the_replay_command_prints_the_decisions_and_makes_the_video(recording, tmp_path):
    import imageio_ffmpeg
    import numpy as np
    import rosbag

    from overt_attention.explanation.debug_images import FOCUS_RGB

    bag_path, _ = recording
    video = tmp_path / "replay.mp4"
    result = subprocess.run(overt_attention("replay", str(bag_path), "--events", "--video", str(video)),
                            capture_output=True, text=True, timeout=120, env=child_env())
    assert result.returncode == 0, result.stderr
    lines = result.stdout.splitlines()
    assert any(re.search(r"social\s+head -> pitch\s+-?\d+\.\d yaw\s+-?\d+\.\d deg", line) for line in lines), result.stdout
    assert any("event" in line and "shift_started" in line for line in lines)
    summary = re.search(r"recorded target changes: (\d+); the same \(.*\): (\d+)", result.stdout)
    assert summary and int(summary.group(1)) >= 4, result.stdout[-2000:]
    assert int(summary.group(2)) == int(summary.group(1)), result.stdout[-2000:]
    assert re.search(r"\d+ traced ticks; (\d+) inputs matched to recorded messages \((\d+) by header stamp or checksum, (\d+) "
                     r"that arrived before the recording began by the nearest, (\d+) stored before the trace began by "
                     r"the nearest\), 0 not found", result.stdout), result.stdout[-2000:]
    with rosbag.Bag(str(bag_path)) as bag:
        images = bag.get_message_count("/naoqi_driver/camera/front/image_raw")
    reader = imageio_ffmpeg.read_frames(str(video))
    meta = next(reader)
    frames = [np.frombuffer(f, dtype=np.uint8).reshape(meta["size"][1], meta["size"][0], 3) for f in reader]
    assert f"wrote {len(frames)} frames" in result.stdout and 0.9 * images <= len(frames) <= images
    # once social mode has decided, the focus ring is drawn (green, allowing for the video's compression)
    ringed = [np.all(np.abs(f.astype(int) - FOCUS_RGB) < 60, axis=2).sum() > 30 for f in frames[len(frames) // 2:]]
    assert sum(ringed) > 0.8 * len(ringed)
