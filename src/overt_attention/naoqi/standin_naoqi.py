"""The stand-in NAOqi's session: ALBasicAwareness, the tests' ``StandInWorld`` service, and the command.

See :mod:`.standin_services` for the robot's services. ALBasicAwareness here starts enabled, as
on a robot in autonomous life, and while enabled and not paused it looks around by itself (a
head shift every :data:`AWARENESS_PERIOD_S`), so a shell that forgets to pause it loses the head.
"""

from __future__ import annotations

import argparse
import json
import logging
import math
import signal
import sys
import threading
from typing import List, Optional, Sequence

from ..types import HeadPose
from . import require_qi
from .standin_services import (
    ALFaceDetection, ALGazeAnalysis, ALMemory, ALMotion, ALPeoplePerception, ALSoundLocalization, ALVideoDevice,
    Recorder, _head_ramp,
)
from .standin_world import StandInWorld

qi = require_qi()
LOGGER = logging.getLogger(__name__)

AWARENESS_PERIOD_S = 1.5
#: Where the awareness stand-in looks, in turn (pitch, yaw) degrees.
AWARENESS_LOOKS_DEG = ((-10.0, 30.0), (-5.0, -30.0), (-15.0, 10.0))
ENGAGEMENT_MODES = ("Unengaged", "FullyEngaged", "SemiEngaged")
TRACKING_MODES = ("Head", "BodyRotation", "WholeBody", "MoveContextually")
STIMULI = ("People", "Touch", "TabletTouch", "Sound", "Movement", "NavigationMotion")


@qi.multiThreaded()
class ALBasicAwareness:
    """Enabled/paused state, engagement and tracking modes, stimuli; moves the head while running."""

    def __init__(self, world: StandInWorld, recorder: Recorder, motion: ALMotion) -> None:
        self._world, self._rec, self._motion = world, recorder, motion
        self._enabled, self._paused = True, False
        self._engagement, self._tracking = "Unengaged", "Head"
        self._stimuli = {name: True for name in STIMULI}
        self._next_look_s = 0.0
        self._look = 0
        self.head_moves = 0
        world.add_tick_hook(self._on_tick)

    @qi.nobind
    def _on_tick(self, now_s: float) -> None:
        if not (self._enabled and not self._paused) or now_s < self._next_look_s:
            return
        self._next_look_s = now_s + AWARENESS_PERIOD_S
        pitch_deg, yaw_deg = AWARENESS_LOOKS_DEG[self._look % len(AWARENESS_LOOKS_DEG)]
        self._look += 1
        self._motion.take_head()
        current = self._world.world.joint_state().pose
        target = HeadPose(math.radians(pitch_deg), math.radians(yaw_deg))
        self._world.world.apply_head_goal(_head_ramp(now_s, current, target, 0.2))
        self.head_moves += 1

    @qi.bind(qi.Void, [qi.Bool])
    def setEnabled(self, enabled):  # noqa: N802
        self._rec.add("ALBasicAwareness", "setEnabled", enabled)
        self._enabled = bool(enabled)

    @qi.bind(qi.Bool, [])
    def isEnabled(self):  # noqa: N802
        self._rec.add("ALBasicAwareness", "isEnabled")
        return self._enabled

    @qi.bind(qi.Void, [])
    def pauseAwareness(self):  # noqa: N802
        self._rec.add("ALBasicAwareness", "pauseAwareness")
        self._paused = True

    @qi.bind(qi.Void, [])
    def resumeAwareness(self):  # noqa: N802
        self._rec.add("ALBasicAwareness", "resumeAwareness")
        self._paused = False

    @qi.bind(qi.Bool, [])
    def isAwarenessPaused(self):  # noqa: N802
        self._rec.add("ALBasicAwareness", "isAwarenessPaused")
        return self._paused

    @qi.bind(qi.Void, [qi.String])
    def setEngagementMode(self, mode):  # noqa: N802
        if mode not in ENGAGEMENT_MODES:
            raise RuntimeError(f"ALBasicAwareness.setEngagementMode: unknown mode {mode!r}")
        self._engagement = mode

    @qi.bind(qi.String, [])
    def getEngagementMode(self):  # noqa: N802
        return self._engagement

    @qi.bind(qi.Void, [qi.String])
    def setTrackingMode(self, mode):  # noqa: N802
        if mode not in TRACKING_MODES:
            raise RuntimeError(f"ALBasicAwareness.setTrackingMode: unknown mode {mode!r}")
        self._tracking = mode

    @qi.bind(qi.String, [])
    def getTrackingMode(self):  # noqa: N802
        return self._tracking

    @qi.bind(qi.Void, [qi.String, qi.Bool])
    def setStimulusDetectionEnabled(self, name, enabled):  # noqa: N802
        if name not in self._stimuli:
            raise RuntimeError(f"ALBasicAwareness.setStimulusDetectionEnabled: unknown stimulus {name!r}")
        self._stimuli[name] = bool(enabled)

    @qi.bind(qi.Bool, [qi.String])
    def isStimulusDetectionEnabled(self, name):  # noqa: N802
        return self._stimuli.get(name, False)


@qi.multiThreaded()
class StandInWorldService:
    """For the tests only (no robot has it): the ground truth, the recorded calls, the scenario clock."""

    def __init__(self, world: StandInWorld, recorder: Recorder, awareness: ALBasicAwareness) -> None:
        self._world, self._rec, self._awareness = world, recorder, awareness

    @qi.bind(qi.String, [])
    def groundTruth(self):  # noqa: N802
        data = json.loads(self._world.ground_truth_json())
        data["awareness_head_moves"] = self._awareness.head_moves
        return json.dumps(data)

    @qi.bind(qi.String, [qi.String])
    def calls(self, service):
        return self._rec.json(service)

    @qi.bind(qi.Void, [])
    def start(self):
        self._world.start()


#: Services a robot may lack (an older NAOqi, a module switched off); ALMotion and ALMemory it always has.
REMOVABLE = ("ALVideoDevice", "ALFaceDetection", "ALPeoplePerception", "ALGazeAnalysis", "ALSoundLocalization",
             "ALBasicAwareness")


def serve(scenario: str, listen: str, *, seed: int = 0, hold: bool = False, without: Sequence[str] = ()):
    """Build the world and the session; returns (session, world, url). The caller closes both."""
    from ..sim.world import SimWorld

    world = StandInWorld(SimWorld.from_scenario(scenario, seed=seed), start=not hold)
    world.world.base.watchdog_s = 1e9  # ALMotion.move keeps going until told otherwise
    recorder = Recorder()
    session = qi.Session()
    session.listenStandalone(listen)
    motion = ALMotion(world, recorder)
    awareness = ALBasicAwareness(world, recorder, motion)
    services = {
        "ALMotion": motion, "ALMemory": ALMemory(world, recorder), "ALVideoDevice": ALVideoDevice(world, recorder),
        "ALFaceDetection": ALFaceDetection(world, recorder), "ALPeoplePerception": ALPeoplePerception(world, recorder),
        "ALGazeAnalysis": ALGazeAnalysis(world, recorder), "ALSoundLocalization": ALSoundLocalization(world, recorder),
        "ALBasicAwareness": awareness, "StandInWorld": StandInWorldService(world, recorder, awareness),
    }
    unknown = [name for name in without if name not in REMOVABLE]
    if unknown:
        raise ValueError(f"--without takes {', '.join(REMOVABLE)}; got {', '.join(unknown)}")
    for name, service in services.items():
        if name not in without:
            session.registerService(name, service)
    session._standin_services = services  # keeps the objects alive as long as the session
    return session, world, session.endpoints()[0]


def main(argv: Optional[List[str]] = None) -> int:
    parser = argparse.ArgumentParser(prog="overt-attention standin-naoqi",
                                     description="a stand-in NAOqi robot driven by the simulator (for tests)")
    parser.add_argument("scenario", help="a shipped scenario name or a YAML file")
    parser.add_argument("--listen", default="tcp://127.0.0.1:0", help="endpoint to listen on (loopback)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--hold", action="store_true", help="keep the world at t = 0 until StandInWorld.start()")
    parser.add_argument("--without", default="", help="comma-separated services this robot lacks, e.g. ALGazeAnalysis")
    args = parser.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="[standin-naoqi] %(levelname)s %(message)s")
    without = [name for name in args.without.split(",") if name]
    session, world, url = serve(args.scenario, args.listen, seed=args.seed, hold=args.hold, without=without)
    stop = threading.Event()
    for signum in (signal.SIGINT, signal.SIGTERM):
        signal.signal(signum, lambda *_: stop.set())
    print(f"listening on {url}", flush=True)
    while not stop.wait(0.2):
        pass
    session.close()
    world.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
