"""``overt-attention naoqi``: the attention core on a NAOqi robot, over LibQi, without ROS.

The shell connects to the robot's session, registers the ``OvertAttention`` service and runs the
same threads as the ROS node (:mod:`overt_attention.runtime.loop`): the control loop, one
supervised tick at a time (:class:`~overt_attention.runtime.supervisor.TickSupervisor`) on a
snapshot of the shared input store, which :class:`~.robot.NaoqiRobot`'s reader threads fill; and
the reporter, which raises the status signal, writes the health report to ALMemory
(``OvertAttention/Diagnostics``) and watches the loop. No mode logic lives here.
"""

from __future__ import annotations

import logging
import signal
import sys
import threading
import time
from typing import List, Optional, Sequence, Tuple

from ..settings.config import Config
from ..control.controller import AttentionController
from ..modes.base import CENTRE_POSE
from ..motion import plan_head_move
from ..runtime.health import Entry, HealthMonitor, summary_line
from ..runtime.inputs import MAX_INPUT_AGE_S, InputStore
from ..runtime.loop import ControlLoop, Reporter, SupervisedThread, note_base_command
from ..runtime.supervisor import TickSupervisor
from ..runtime.validation import InputValidator
from ..types import Action, BaseRotation, ModeName, ModeStatus
from . import conversions as conv
from . import require_qi
from .robot import NaoqiRobot, NaoqiSettings
from .service import SERVICE_NAME, make_service

LOGGER = logging.getLogger("overt_attention.naoqi")
NODE_NAME = "overtAttention"
#: How long the service waits for a tick in progress before answering without it.
LOCK_WAIT_S = 0.25
#: The exit code when the robot's session went away (a supervisor may start the shell again).
EXIT_CONNECTION_LOST = 2
DIAGNOSTICS_KEY = "OvertAttention/Diagnostics"
SUMMARY_KEY = "OvertAttention/Summary"
#: Where each input comes from, for the log and the health report.
SOURCES = {
    "JointStates": "ALMotion.getAngles", "FaceDetection": conv.FACE_DETECTED_KEY,
    "SoundLocalization": conv.SOUND_LOCATED_KEY, "RobotPose": "ALMotion.getRobotPosition",
    "Camera": "ALVideoDevice (top camera)",
}


class NaoqiShell:
    """The supervised controller, the robot and the service, run by the shared loop and reporter."""

    def __init__(self, config: Config, settings: NaoqiSettings, session) -> None:
        self.config = config
        self.controller = AttentionController(config)
        self.supervisor = TickSupervisor(self.controller)
        # The tick lock; the inputs have their own, so a tick that hangs holds up neither the readers
        # nor (they wait at most LOCK_WAIT_S) the service.
        self.lock = threading.Lock()
        self.stopping = False
        #: Set by the watchdog when the loop stayed stalled: the shell exits with this code.
        self.exit_request: Optional[tuple] = None
        #: Set by the robot readers on a new face or voice, to wake the loop.
        self.percept_arrived = threading.Event()
        self._known = (self.controller.mode, self.controller.status)
        self.base_moving_since_wall: Optional[float] = None
        self.base_last_command_wall = 0.0
        self.health = HealthMonitor(NODE_NAME, config.control_rate_hz,
                                    {role: (source, MAX_INPUT_AGE_S[role]) for role, source in SOURCES.items()})
        validator = InputValidator(self.controller.envelope.head, face_image_size=config.face_image_size)
        self.inputs = InputStore(SOURCES, self.health, validator, threading.Lock(), clock=time.monotonic, log=LOGGER)
        self.loop = ControlLoop(self, LOGGER)
        self.robot = NaoqiRobot(session, settings, camera=config.camera, projection=config.camera_projection,
                                inputs=self.inputs, on_percept=self.percept_arrived.set,
                                latencies_s=(config.face_detection_latency_s, config.sound_detection_latency_s))
        self.reporter = Reporter(self, LOGGER)
        self.service = make_service(self._set_mode, self._get_mode)
        self._session = session
        self._service_id: Optional[int] = None
        self.threads: List[SupervisedThread] = []

    # -- the service -------------------------------------------------------------------------------
    def _set_mode(self, state: str, location: Tuple[float, float, float]) -> Tuple[bool, str]:
        if not self.lock.acquire(timeout=LOCK_WAIT_S):
            return False, f"the control loop is stalled (a tick has not ended for {LOCK_WAIT_S:.2f} s)"
        try:
            result = self.supervisor.set_mode(state, location, pose=self.inputs.latest("RobotPose"))
        finally:
            self.lock.release()
        return result.success, result.message

    def _get_mode(self, wait_s: float = 0.25) -> Tuple[ModeName, ModeStatus]:
        """(mode, status) read under the tick lock, or the last one read when a tick holds it longer."""
        if self.lock.acquire(timeout=wait_s) if wait_s > 0 else self.lock.acquire(blocking=False):
            try:
                self._known = (self.controller.mode, self.controller.status)
            finally:
                self.lock.release()
        return self._known

    def start(self) -> None:
        self.robot.start()
        # The service is served from this process: robot-side clients connect to this endpoint.
        self._session.listen(self.robot.settings.listen)
        self._service_id = self._session.registerService(SERVICE_NAME, self.service)
        LOGGER.info("serving %s (setMode, getMode, modeChanged); mode disabled", SERVICE_NAME)
        self.publish_status()
        self.threads = [SupervisedThread("control-loop", self.loop.iteration, lambda: self.stopping, LOGGER),
                        SupervisedThread("reporter", self.reporter.iteration, lambda: self.stopping, LOGGER)]

    # -- what the shared loop asks of the shell (runtime.loop.Shell) ---------------------------------
    clock_name = "monotonic clock"

    def now(self) -> float:
        return time.monotonic()

    def act(self, decision: Action, now_s: float) -> None:
        if decision.reason and self.config.verbose:
            LOGGER.info("%s [decided at %.3f s]", decision.reason, now_s)
        if decision.base is not None:
            note_base_command(self, decision.base)
        try:
            self.robot.act(decision, now_s)
        except Exception:
            self.stop_base()
            raise

    def retry_due(self, now_s: float) -> bool:
        return False  # head calls are not retried: the next decision sends a new one

    def publish_status(self, force: bool = False, wait_s: float = 0.25) -> None:
        self.service.publish(self._get_mode(wait_s))  # raised on a change only; getMode reads the state itself

    def publish_health(self, entries: List[Entry]) -> None:
        report = [[int(e.level), e.name, e.message, [list(kv) for kv in e.values]] for e in entries]
        self.robot.memory.insertData(DIAGNOSTICS_KEY, report, _async=True)
        self.robot.memory.insertData(SUMMARY_KEY, summary_line(entries), _async=True)

    def head_description(self) -> str:
        return "connected" if self._session.isConnected() else "NOT connected"

    def make_safe(self) -> None:
        self.stop_base()
        self.robot.motion.killTasksUsingResources(conv.HEAD_JOINTS, _async=True)

    def stop_base(self) -> None:
        note_base_command(self, BaseRotation(stop=True))
        self.robot.motion.stopMove(_async=True)

    def describe_inputs(self, roles: Sequence[str]) -> str:
        return ", ".join(SOURCES.get(role, role) for role in roles)

    def after_step(self, now_s: float, percepts, decision: Action) -> None:
        pass  # no explanation topics in the NAOqi shell (yet)

    def tick_traced(self) -> bool:
        return False  # no recording in the NAOqi shell

    def publish_trace(self, trace) -> None:
        pass

    def update_inputs(self, now_wall: float) -> None:
        pass  # the camera subscription is the robot's (naoqi/robot.py)

    def thread_errors(self) -> int:
        return sum(t.errors for t in self.threads) + sum(t.errors for t in self.robot.threads)

    def ensure_alive(self) -> None:
        for thread in self.threads + self.robot.threads:
            thread.ensure_alive()

    # -- shutdown --------------------------------------------------------------------------------------
    def shutdown(self, connected: bool = True) -> None:
        """Stop the threads; unregister, stop the base, centre the head, restore ALBasicAwareness."""
        self.stopping = True
        for thread in self.threads:
            thread.join(1.0)
        if not connected:
            LOGGER.error("the connection to NAOqi is lost: the base, the head and ALBasicAwareness could not be "
                         "made safe or restored from here")
            return
        if self._service_id is not None:
            try:
                self._session.unregisterService(self._service_id)
            except Exception as error:  # noqa: BLE001
                LOGGER.error("could not unregister %s: %s", SERVICE_NAME, error)
        joints = self.robot.latest("JointStates")
        centre = self.controller.envelope.enforce_head(plan_head_move(CENTRE_POSE, time.monotonic(), joints))
        self.robot.stop(centre)
        LOGGER.info("terminated")


def run(config: Config, settings: NaoqiSettings) -> int:
    """Connect, serve and tick until SIGINT, SIGTERM or a lost session; returns the exit code."""
    qi = require_qi()
    session = qi.Session()
    try:
        session.connect(settings.url)
    except RuntimeError as error:
        LOGGER.error("cannot connect to NAOqi at %s: %s", settings.url, error)
        return 1
    shell = NaoqiShell(config, settings, session)
    stop, lost = threading.Event(), threading.Event()
    for signum in (signal.SIGINT, signal.SIGTERM):
        signal.signal(signum, lambda *_: stop.set())

    def on_disconnected(*_args) -> None:
        lost.set()
        stop.set()

    session.disconnected.connect(on_disconnected)
    try:
        shell.start()
        while not stop.wait(0.1):
            shell.ensure_alive()
            if shell.exit_request is not None:
                LOGGER.critical("%s; exiting with code %d for a supervisor to start a fresh shell", shell.exit_request[1],
                                shell.exit_request[0])
                break
    finally:
        code = EXIT_CONNECTION_LOST if lost.is_set() else 0  # closing the session below raises disconnected
        if shell.exit_request is not None and not lost.is_set():
            code = shell.exit_request[0]
        shell.shutdown(connected=code == 0)
        session.close()
    return code


def main(config_path: Optional[str], settings: NaoqiSettings) -> int:
    from ..settings.config import DEFAULT_CONFIG_PATH, ConfigError, load_config

    logging.basicConfig(level=logging.INFO, format="[overtAttention] %(levelname)s %(name)s: %(message)s", stream=sys.stdout)
    problems = settings.problems()
    try:
        config = load_config(config_path or str(DEFAULT_CONFIG_PATH))
    except ConfigError as error:
        problems += list(error.problems)
        config = None
    for problem in problems:
        LOGGER.error("configuration error: %s", problem)
    if problems or config is None:
        return 1
    for line in config.describe():
        LOGGER.info("%s", line)
    return run(config, settings)
