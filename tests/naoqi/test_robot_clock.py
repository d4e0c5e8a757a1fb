"""The shell's robot side without a robot: the clock offset, and percepts dated when the robot's clock disagrees."""

from __future__ import annotations

import math

import pytest

import logging
import threading

from overt_attention.naoqi import conversions as conv
from overt_attention.naoqi.robot import ClockMap, NaoqiRobot, NaoqiSettings
from overt_attention.naoqi.shell import SOURCES
from overt_attention.runtime.health import HealthMonitor
from overt_attention.runtime.inputs import InputStore
from overt_attention.runtime.validation import InputValidator
from overt_attention.types import Face, FaceFrame, SoundDirection


KEYS = [conv.FACE_DETECTED_KEY, conv.PEOPLE_DETECTED_KEY, conv.SOUND_LOCATED_KEY]


class FakeClock:
    def __init__(self) -> None:
        self.now_s = 100.0

    def __call__(self) -> float:
        return self.now_s


class FakeMemory:
    """ALMemory on a robot whose clock is ``robot = local + skew``, each call taking ``delays`` in turn."""

    def __init__(self, clock: FakeClock, skew_s: float, delays_s) -> None:
        self.clock, self.skew_s, self.delays = clock, skew_s, list(delays_s)
        self.values = {}
        self._inserted_s = 0.0

    def insertData(self, key, value):  # noqa: N802
        delay = self.delays.pop(0)
        self.clock.now_s += delay  # the request travels
        self._inserted_s = self.clock.now_s + self.skew_s
        self.clock.now_s += delay  # the answer travels

    def getTimestamp(self, key):  # noqa: N802
        seconds, micro = conv.stamp_to_naoqi(self._inserted_s)
        return [0, seconds, micro]

    def getListData(self, keys):  # noqa: N802
        return [self.values.get(k, []) for k in keys]


@pytest.mark.parametrize("skew_s", [1.7e9, -3.25, 0.0])
def test_clock_offset_from_the_quickest_probe(skew_s):
    clock = FakeClock()
    memory = FakeMemory(clock, skew_s, [0.030, 0.002, 0.050, 0.010, 0.004])
    clock_map = ClockMap(clock)
    clock_map.measure(memory)
    assert clock_map.uncertainty_s == pytest.approx(0.002)
    assert clock_map.offset_s == pytest.approx(-skew_s, abs=clock_map.uncertainty_s + 1e-6)


class FakeService:
    def __getattr__(self, name):
        return lambda *args, **kwargs: None


class FakeSession:
    def __init__(self, memory) -> None:
        self.memory = memory

    def service(self, name):
        return self.memory if name == "ALMemory" else FakeService()


def robot_with(memory, clock, offset_s):
    health = HealthMonitor("test", 50.0, {role: (source, None) for role, source in SOURCES.items()})
    inputs = InputStore(SOURCES, health, InputValidator(), threading.Lock(), clock=clock, log=logging.getLogger("test"))
    robot = NaoqiRobot(FakeSession(memory), NaoqiSettings(url="tcp://fake:9559"), latencies_s=(0.12, 0.07),
                       camera="FrontCamera", projection="pinhole", inputs=inputs, clock=clock)
    robot.clock_map.offset_s = offset_s
    return robot


def test_percepts_keep_the_robot_stamps_mapped_onto_the_local_clock():
    clock = FakeClock()
    memory = FakeMemory(clock, 1000.0, [])
    robot = robot_with(memory, clock, -1000.0)
    model = robot.model
    memory.values[conv.FACE_DETECTED_KEY] = conv.face_detected_value(FaceFrame(1099.9, (Face("1", 160, 120, 0.0),)), model)
    memory.values[conv.SOUND_LOCATED_KEY] = conv.sound_located_value(SoundDirection(1099.95, 0.4), confidence=0.8)
    robot._poll_perception(memory.getListData(KEYS))
    assert robot.latest("FaceDetection").stamp_s == pytest.approx(99.9, abs=1e-6)
    assert robot.latest("SoundLocalization").stamp_s == pytest.approx(99.95, abs=1e-6)
    assert robot.latest("SoundLocalization").azimuth_rad == pytest.approx(0.4)


def test_stamps_on_another_clock_fall_back_to_arrival_minus_the_latency():
    clock = FakeClock()
    memory = FakeMemory(clock, 0.0, [])
    robot = robot_with(memory, clock, 0.0)  # the offset says same clock, but the stamps are from elsewhere
    memory.values[conv.FACE_DETECTED_KEY] = conv.face_detected_value(FaceFrame(5.0, (Face("1", 160, 120, 0.0),)), robot.model)
    memory.values[conv.SOUND_LOCATED_KEY] = conv.sound_located_value(SoundDirection(500.0, -0.2), confidence=0.8)
    robot._poll_perception(memory.getListData(KEYS))
    assert robot.latest("FaceDetection").stamp_s == pytest.approx(100.0 - 0.12)
    assert robot.latest("SoundLocalization").stamp_s == pytest.approx(100.0 - 0.07)


def test_a_repeated_value_is_not_a_new_percept_and_a_quiet_voice_is_none():
    clock = FakeClock()
    memory = FakeMemory(clock, 0.0, [])
    woken = []
    robot = robot_with(memory, clock, 0.0)
    robot._on_percept = lambda: woken.append(clock.now_s)
    memory.values[conv.FACE_DETECTED_KEY] = conv.face_detected_value(FaceFrame(99.9, (Face("1", 160, 120, 0.0),)), robot.model)
    memory.values[conv.SOUND_LOCATED_KEY] = conv.sound_located_value(SoundDirection(99.9, 0.1), confidence=0.1)
    robot._poll_perception(memory.getListData(KEYS))
    clock.now_s += 0.02
    robot._poll_perception(memory.getListData(KEYS))
    assert len(woken) == 1 and robot.latest("SoundLocalization") is None
    memory.values[conv.FACE_DETECTED_KEY] = []  # faces lost: the latest face frame stays, as over ROS
    robot._poll_perception(memory.getListData(KEYS))
    assert robot.latest("FaceDetection").stamp_s == pytest.approx(99.9) and not math.isnan(robot.latest("FaceDetection").stamp_s)
