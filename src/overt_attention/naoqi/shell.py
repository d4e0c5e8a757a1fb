"""``overt-attention naoqi``: the attention core on a NAOqi robot, over LibQi, without ROS.

The shell connects to the robot's session, registers the ``OvertAttention`` service, and runs the
control loop: a snapshot of the latest inputs (:class:`~.robot.NaoqiRobot` reads them in its own
threads), one controller step, what it decided sent. No mode logic lives here.
"""

from __future__ import annotations

import logging
import signal
import sys
import threading
import time
from typing import Optional, Tuple

from ..config import Config
from ..controller import AttentionController
from ..modes.base import CENTRE_POSE
from ..motion import plan_head_move
from ..types import ModeName, ModeStatus
from . import require_qi
from .robot import NaoqiRobot, NaoqiSettings
from .service import SERVICE_NAME, make_service

LOGGER = logging.getLogger("overt_attention.naoqi")

IDLE_RATE_HZ = 5.0
#: The exit code when the robot's session went away (a supervisor may start the shell again).
EXIT_CONNECTION_LOST = 2
HEARTBEAT_PERIOD_S = 10.0


class NaoqiShell:
    """The controller, the robot and the service, ticked by one supervised loop."""

    def __init__(self, config: Config, settings: NaoqiSettings, session) -> None:
        self.config = config
        self.controller = AttentionController(config)
        self._lock = threading.Lock()
        self._woken = threading.Event()
        self._stop = threading.Event()
        self.robot = NaoqiRobot(session, settings, camera=config.camera, projection=config.camera_projection,
                                on_percept=self._woken.set)
        self.service = make_service(self._set_mode, self._get_mode)
        self._session = session
        self._service_id: Optional[int] = None
        self.tick_errors = 0
        self._last_idle_tick_s = -1e9

    def _set_mode(self, state: str, location: Tuple[float, float, float]) -> Tuple[bool, str]:
        with self._lock:
            result = self.controller.set_mode(state, location)
        return result.success, result.message

    def _get_mode(self) -> Tuple[ModeName, ModeStatus]:
        with self._lock:
            return self.controller.mode, self.controller.status

    def start(self) -> None:
        self.robot.start()
        # The service is served from this process: robot-side clients connect to this endpoint.
        self._session.listen(self.robot.settings.listen)
        self._service_id = self._session.registerService(SERVICE_NAME, self.service)
        LOGGER.info("serving %s (setMode, getMode, modeChanged); mode disabled", SERVICE_NAME)
        self.service.publish()

    def run(self, stop: threading.Event) -> None:
        """Tick at the control rate (and at once on a new face or voice) until ``stop``."""
        period = 1.0 / self.config.control_rate_hz
        next_heartbeat = time.monotonic() + HEARTBEAT_PERIOD_S
        while not stop.is_set():
            woken = self._woken.wait(period)
            self._woken.clear()
            self.tick(woken)
            if time.monotonic() >= next_heartbeat:
                next_heartbeat += HEARTBEAT_PERIOD_S
                self._heartbeat()

    def tick(self, woken: bool = False) -> None:
        """One supervised tick: an exception is reported, the robot made safe, the loop goes on."""
        now = time.monotonic()
        try:
            with self._lock:
                if not woken and self.controller.idle and now - self._last_idle_tick_s < 1.0 / IDLE_RATE_HZ:
                    return
                self._last_idle_tick_s = now
                decision = self.controller.step(self.robot.snapshot(), now)
            self.robot.act(decision, now)
            self.service.publish()
        except Exception:  # noqa: BLE001
            self.tick_errors += 1
            LOGGER.exception("control tick failed (%d so far); stopping the base and going on", self.tick_errors)
            try:
                self.robot.motion.stopMove(_async=True)
            except Exception:  # noqa: BLE001
                LOGGER.error("could not stop the base after the failed tick")

    def _heartbeat(self) -> None:
        mode, _status = self._get_mode()
        silent = [r for r in ("joints", "pose", "faces", "sound", "image") if r not in self.robot.received_s]
        line = f"running; mode {mode.value}; tick errors {self.tick_errors}; reader errors {self.robot.errors or 0}"
        if silent:
            line += "; nothing yet from " + ", ".join(silent)
        LOGGER.info(line)

    def shutdown(self, connected: bool = True) -> None:
        """Unregister the service, stop the base, centre the head, restore ALBasicAwareness."""
        if not connected:
            LOGGER.error("the connection to NAOqi is lost: the base, the head and ALBasicAwareness could not be "
                         "made safe or restored from here")
            return
        if self._service_id is not None:
            try:
                self._session.unregisterService(self._service_id)
            except Exception as error:  # noqa: BLE001
                LOGGER.error("could not unregister %s: %s", SERVICE_NAME, error)
        joints = self.robot.latest("joints")
        centre = self.controller.envelope.enforce_head(plan_head_move(CENTRE_POSE, time.monotonic(), joints))
        self.robot.stop(centre)
        LOGGER.info("terminated")


def run(config: Config, settings: NaoqiSettings) -> int:
    """Connect, serve and tick until SIGINT or SIGTERM; returns the exit code."""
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
        loop = threading.Thread(target=shell.run, args=(stop,), name="control-loop", daemon=True)
        loop.start()
        while not stop.wait(0.1):
            if not loop.is_alive():
                LOGGER.error("the control loop ended unexpectedly")
                break
        stop.set()
        loop.join(timeout=2.0)
    finally:
        code = EXIT_CONNECTION_LOST if lost.is_set() else 0  # closing the session below raises disconnected
        shell.shutdown(connected=code == 0)
        session.close()
    return code


def main(config_path: Optional[str], settings: NaoqiSettings) -> int:
    from ..config import DEFAULT_CONFIG_PATH, ConfigError, load_config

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
