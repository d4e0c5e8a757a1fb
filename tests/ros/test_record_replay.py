"""A session recorded in the simulator replays through the core offline with the same decisions.

The simulator (``social_quiet_group``: three people, nobody speaks, habituation moves social
attention from one to the next every couple of seconds), the node and ``overt-attention record``
run on simulation time; social mode is requested over the service. The bag is then replayed with
``overt-attention replay`` (the command a user runs) and in process.

The decisions compared are whom the robot attends and when: the replay's ``target_changed``
events must be the node's (recorded on ``/overtAttention/events``), the same people in the same
order, each within 0.25 s (one face message; measured here: 0.03 to 0.11 s later). The head goals
are compared too and reported, not required to be equal: the replay's ticks run a few milliseconds
off the live node's (its timer's phase, a joint state more or less in a snapshot), which moves a
goal for a person's noisy face box by a tick or a degree, and the goals after it follow from a
different motion state (measured: 40 of 63 the same within 0.1 s and 2°; with a walking person
45 to 53 of 55). Their numbers must agree within a quarter.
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


#: Target changes a replay may decide differently from the live node (a face message on the other
#: side of a wall-clock tick).
MAX_TARGET_MISMATCHES = 1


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

    from overt_attention.offline import compare_targets
    from overt_attention.ros.replay import (
        GOAL_ANGLE_TOLERANCE_RAD, GOAL_TIME_TOLERANCE_S, TARGET_TIME_TOLERANCE_S, compare_head_goals, recorded_config,
        recorded_head_goals, recorded_target_changes, replay, replayed_target_changes,
    )

    bag_path, _ = recording
    with rosbag.Bag(str(bag_path)) as bag:
        config = recorded_config(bag, None)
        assert config.platform == "simulator"
        started = time.perf_counter()
        ticks, goals = replay(bag, config, quiet=True)
        elapsed_s = time.perf_counter() - started
        recorded = recorded_head_goals(bag, config)
        recorded_targets = recorded_target_changes(bag)
        length_s = bag.get_end_time() - bag.get_start_time()
        _, again = replay(bag, config, quiet=True)
    assert again == goals  # deterministic
    targets = replayed_target_changes(ticks)
    same, target_problems = compare_targets(targets, recorded_targets, time_tolerance_s=TARGET_TIME_TOLERANCE_S)
    print(f"target changes: recorded {recorded_targets}, replayed {targets}")
    assert len(recorded_targets) >= 4  # habituation moved attention among the three
    # The node ticks on the wall clock: under load one face message can fall on the other side of a
    # tick, so one target change may differ; every other one must be the same, in order.
    assert same >= len(recorded_targets) - MAX_TARGET_MISMATCHES, target_problems
    assert abs(len(targets) - len(recorded_targets)) <= MAX_TARGET_MISMATCHES, target_problems
    matched, problems = compare_head_goals(goals, recorded, time_tolerance_s=GOAL_TIME_TOLERANCE_S,
                                           angle_tolerance_rad=GOAL_ANGLE_TOLERANCE_RAD)
    print(f"{length_s:.1f} s replayed in {elapsed_s:.2f} s; {len(goals)} replayed goals, {len(recorded)} recorded, "
          f"{matched} the same; {problems[:5]}")
    assert len(recorded) >= len(recorded_targets)
    assert abs(len(goals) - len(recorded)) <= 0.25 * len(recorded), problems
    assert elapsed_s < length_s / 2.0


def test_the_replay_command_prints_the_decisions_and_makes_the_video(recording, tmp_path):
    import imageio_ffmpeg
    import numpy as np
    import rosbag

    from overt_attention.debug_images import FOCUS_RGB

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
    assert int(summary.group(2)) >= int(summary.group(1)) - MAX_TARGET_MISMATCHES, result.stdout[-2000:]
    with rosbag.Bag(str(bag_path)) as bag:
        images = bag.get_message_count("/naoqi_driver/camera/front/image_raw")
    reader = imageio_ffmpeg.read_frames(str(video))
    meta = next(reader)
    frames = [np.frombuffer(f, dtype=np.uint8).reshape(meta["size"][1], meta["size"][0], 3) for f in reader]
    assert f"wrote {len(frames)} frames" in result.stdout and 0.9 * images <= len(frames) <= images
    # once social mode has decided, the focus ring is drawn (green, allowing for the video's compression)
    ringed = [np.all(np.abs(f.astype(int) - FOCUS_RGB) < 60, axis=2).sum() > 30 for f in frames[len(frames) // 2:]]
    assert sum(ringed) > 0.8 * len(ringed)


def test_the_replay_ticks_with_the_node_s_constants():
    """The offline runner mirrors the node's loop and inputs (it cannot import them: they are ROS)."""
    from overt_attention import offline
    from overt_attention.ros import inputs, loop

    assert offline.MIN_WOKEN_INTERVAL_S == loop.MIN_WOKEN_INTERVAL_S
    assert offline.IDLE_RATE_HZ == loop.IDLE_RATE_HZ
    assert offline.MAX_INPUT_AGE_S == inputs.MAX_INPUT_AGE_S
