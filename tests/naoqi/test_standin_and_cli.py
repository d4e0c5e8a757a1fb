"""The stand-in NAOqi behaves as the robot's services do; the command says what is wrong when it cannot run."""

from __future__ import annotations

import math
import subprocess
import sys
import time

import pytest
import qi

from overt_attention.naoqi import conversions as conv
from overt_attention.naoqi.standin_naoqi import serve

from naoqi_harness import REPO, child_env, overt_attention, wait_until


@pytest.fixture(scope="module")
def robot():
    session, world, url = serve("one_person", "tcp://127.0.0.1:0")
    client = qi.Session()
    client.connect(url)
    client.service("ALBasicAwareness").pauseAwareness()
    yield client, world
    client.close()
    session.close()
    world.close()


def test_angle_interpolation_blocks_until_the_motion_ends_and_a_newer_command_ends_it(robot):
    client, _world = robot
    motion = client.service("ALMotion")
    start = time.monotonic()
    motion.angleInterpolation(["HeadPitch", "HeadYaw"], [[-0.1], [0.3]], [[0.6], [0.6]], True)
    blocked_s = time.monotonic() - start
    assert 0.55 <= blocked_s < 3.0  # the motion's 0.6 s, and not forever (a loaded machine adds some)
    # at the target: the sensed angles trail the commanded end by a simulation step or two (0.0003 rad seen loaded)
    assert motion.getAngles(conv.HEAD_JOINTS, True) == pytest.approx([-0.1, 0.3], abs=2e-3)
    running = motion.angleInterpolation(["HeadYaw"], [[-0.3]], [[2.0]], True, _async=True)
    time.sleep(0.3)
    motion.setAngles(["HeadYaw"], [0.0], 0.2)  # takes the joint over: the blocking call returns
    running.value(1000)
    assert time.monotonic() - start - blocked_s < 1.9  # ended before its own 2.0 s


def test_move_to_blocks_and_turns_the_base(robot):
    client, _world = robot
    motion = client.service("ALMotion")
    before = motion.getRobotPosition(True)[2]
    start = time.monotonic()
    motion.moveTo(0.0, 0.0, math.radians(30.0))
    assert time.monotonic() - start > 0.3
    assert math.degrees(motion.getRobotPosition(True)[2] - before) == pytest.approx(30.0, abs=0.1)
    with pytest.raises(RuntimeError, match="rotates in place"):
        motion.moveTo(0.5, 0.0, 0.0)
    motion.moveTo(0.0, 0.0, math.radians(-30.0))  # back, for the next test


def test_extractors_write_only_while_subscribed_and_faces_clear_when_lost(robot):
    client, world = robot
    memory = client.service("ALMemory")
    motion = client.service("ALMotion")
    motion.setAngles(conv.HEAD_JOINTS, [-0.2, 0.15], 1.0)  # amara in view
    time.sleep(0.5)
    with pytest.raises(RuntimeError, match="does not exist"):  # nothing written while unsubscribed
        memory.getData(conv.FACE_DETECTED_KEY)
    with pytest.raises(RuntimeError, match="does not exist"):
        memory.getListData([conv.FACE_DETECTED_KEY, conv.SOUND_LOCATED_KEY])
    face = client.service("ALFaceDetection")
    face.subscribe("test", 100, 0.0)
    wait_until(lambda: conv.FACE_DETECTED_KEY in memory.getDataListName(), 2.0, "no FaceDetected while subscribed")
    value = memory.getData(conv.FACE_DETECTED_KEY)
    assert len(value) == 5 and len(value[0]) == 2 and value[1][0][0][0] == 0
    motion.setAngles(["HeadYaw"], [1.5], 1.0)  # look away: the face is lost
    wait_until(lambda: memory.getData(conv.FACE_DETECTED_KEY) == [], 3.0, "FaceDetected not cleared")
    face.unsubscribe("test")
    assert world.subscribed["ALFaceDetection"] == set()


def test_a_camera_image_is_an_alimage_container(robot):
    client, _world = robot
    video = client.service("ALVideoDevice")
    handle = video.subscribeCamera("test", 0, 1, conv.RGB_COLOUR_SPACE, 15)
    second = video.subscribeCamera("test", 0, 1, conv.RGB_COLOUR_SPACE, 15)
    assert second != handle  # a name in use gets a suffix
    frame = conv.image_from_container(video.getImageRemote(handle))
    assert frame.pixels.shape == (240, 320, 3) and frame.pixels.std() > 5.0
    assert abs(frame.stamp_s - time.time()) < 1.0  # robot clock: wall seconds
    for h in (handle, second):
        assert video.unsubscribe(h)


def test_without_qi_the_command_says_how_to_install_it(tmp_path):
    (tmp_path / "qi.py").write_text("raise ImportError('No module named qi (hidden for this test)')\n")
    result = subprocess.run(overt_attention("naoqi", "--url", "tcp://127.0.0.1:9"), capture_output=True, text=True,
                            env=child_env(PYTHONPATH=str(tmp_path)), cwd=str(REPO), timeout=60)
    assert result.returncode == 1
    assert "pip install 'overt-attention[naoqi]'" in result.stderr and "qi>=3.1.5,<3.2" in result.stderr


def test_an_unreachable_robot_is_an_error_not_a_hang():
    start = time.monotonic()
    result = subprocess.run(overt_attention("naoqi", "--url", "tcp://127.0.0.1:9"), capture_output=True, text=True,
                            env=child_env(), cwd=str(REPO), timeout=60)
    assert result.returncode == 1 and "cannot connect to NAOqi at tcp://127.0.0.1:9" in result.stdout
    assert time.monotonic() - start < 30.0


def test_a_bad_resolution_is_refused():
    result = subprocess.run(overt_attention("naoqi", "--url", "tcp://127.0.0.1:9", "--resolution", "300x200"),
                            capture_output=True, text=True, env=child_env(), cwd=str(REPO), timeout=60)
    assert result.returncode == 1 and "no 300x200 resolution" in result.stdout


def test_a_lost_robot_ends_the_shell_with_its_own_exit_code():
    from naoqi_harness import NaoqiRun

    run = NaoqiRun("empty_room")
    try:
        run.start_world()
        assert run.oa.setMode("seeking", 0.0, 0.0, 0.0) == 1
        time.sleep(1.0)
        run.robot.popen.kill()
        start = time.monotonic()
        code = run.shell.popen.wait(20)
        print(f"the shell exited with {code} {time.monotonic() - start:.2f} s after the robot went away")
        assert code == 2 and time.monotonic() - start < 10.0
        assert "the connection to NAOqi is lost" in run.shell.log()
    finally:
        run.close()


def test_a_robot_without_gaze_analysis_sound_or_awareness_still_serves_location():
    from naoqi_harness import NaoqiRun, axis_miss_deg

    run = NaoqiRun("one_person", without="ALGazeAnalysis,ALSoundLocalization,ALBasicAwareness")
    try:
        run.start_world()
        point = (3.0, -0.5, 1.0)
        assert run.oa.setMode("location", *point) == 1
        time.sleep(3.0)
        miss = axis_miss_deg(run.truth(), point)
        print(f"without three services: location miss {miss:.3f} deg")
        assert miss < 0.5
        log = run.shell.log()
        for name in ("ALGazeAnalysis", "ALSoundLocalization", "ALBasicAwareness"):
            assert f"{name} is not available" in log
        assert run.stop_shell() == 0
    finally:
        run.close()
