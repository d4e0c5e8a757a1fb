"""The simulated Pepper in a room with people, as a library: deterministic, no ROS, faster than real time.

:class:`SimWorld` owns a pybullet client in DIRECT mode with the mesh-free Pepper model (built at
set-up by ``tools/build_sim_model.py`` from the URDF that ships with ``qibullet``), the room and the
people of a scenario, the head and base plants (``plants.py``) and the perception stand-ins.

Time is simulation time, passed in: ``step(now_s)`` advances everything to ``now_s``, handling on
the way every camera frame (the face detector runs on each; images are rendered only when asked
for) and every sound buffer at its own time, with the robot and the people where they were then.
Percepts are stamped with their capture time and handed out by ``poll_faces``/``poll_sound`` once
their latency has passed.

Typical use::

    world = SimWorld.from_scenario("one_person", seed=0)
    for k in range(1, 101):
        now = k * 0.02
        world.step(now)
        faces = world.poll_faces(now)      # FaceFrames due by now (maybe none)
        joints = world.joint_state()
    truth = world.ground_truth(now)
    world.close()
"""

from __future__ import annotations

import logging
import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Dict, List, Optional, Tuple, Union

import numpy as np
import pybullet as pb

from ..perception.geometry import CAMERAS, CameraModel, CameraSpec
from ..types import Action, BaseRotation, CameraFrame, FaceFrame, HeadPose, HeadTrajectory, JointStateSample, RobotPose, SoundDirection
from .people import PersonMotion, PersonState
from .perception import (
    CameraPose, DeliveryQueue, FaceDetectorStandIn, FaceView, SoundLocaliserStandIn, view_faces,
)
from .plants import BasePlant, HeadPlant, apply_action
from .render import CameraRenderer, FAR_M, Rendered, Scene, quiet_stdout, yaw_quaternion
from .scenario import Scenario, load_scenario

LOGGER = logging.getLogger(__name__)

#: Where ``make setup`` writes the model, relative to the repository root.
MODEL_RELATIVE_PATH = Path("build") / "sim" / "pepper_nomesh.urdf"
#: Environment variable that points at another model file.
MODEL_ENV = "OVERT_ATTENTION_SIM_MODEL"
#: The URDF link each camera is rendered from, and that camera's offset from the link (m).
#: The RealSense has no link in Pepper's URDF; it is placed on the ``Head`` link at the mount
#: position the core's geometry uses.
CAMERA_LINKS: Dict[str, Tuple[str, Optional[Tuple[float, float, float]]]] = {
    "FrontCamera": ("CameraTop_frame", None),
    "StereoCamera": ("CameraTop_frame", None),
    "RealSenseCamera": ("Head", CAMERAS["RealSenseCamera"].position_in_head_m),
}
#: Arms hanging down beside the body (Pepper's zero pose points them forward into the camera view).
ARM_REST_RAD = {
    "LShoulderPitch": 1.55, "RShoulderPitch": 1.55, "LShoulderRoll": 0.12, "RShoulderRoll": -0.12,
    "LElbowRoll": -0.15, "RElbowRoll": 0.15,
}


class SimModelMissingError(FileNotFoundError):
    """The mesh-free Pepper model has not been built."""


def default_model_path() -> Path:
    """The model file: ``$OVERT_ATTENTION_SIM_MODEL`` if set, else ``build/sim/`` in the source tree."""
    env = os.environ.get(MODEL_ENV)
    if env:
        return Path(env)
    return Path(__file__).resolve().parents[3] / MODEL_RELATIVE_PATH


def require_model(path: Optional[Path] = None) -> Path:
    """Return the model path, or raise :class:`SimModelMissingError` saying how to build it."""
    model = Path(path) if path is not None else default_model_path()
    if not model.is_file():
        raise SimModelMissingError(
            f"the simulator's Pepper model {model} does not exist; run `make setup` "
            f"(it runs `python tools/build_sim_model.py {MODEL_RELATIVE_PATH}` after installing pybullet and qibullet)"
        )
    return model


@dataclass(frozen=True)
class PersonTruth:
    """Where one person really is and what they do, and how the camera sees their face."""

    name: str
    label: str
    position_m: Tuple[float, float]
    face_centre_m: Tuple[float, float, float]
    heading_rad: float
    looking_at_robot: bool
    speaking: bool
    walking: bool
    mutual_gaze: bool
    angle_from_axis_rad: float
    face_px: Optional[Tuple[float, float]]
    face_visible: bool
    distance_m: float


@dataclass(frozen=True)
class GroundTruth:
    """The state of the world at ``stamp_s``: the robot, the camera and every person.

    ``centre_person`` is the person whose body, head or face the optical axis meets first (None
    when it meets a wall, an object or nothing); ``speakers`` those speaking.
    """

    stamp_s: float
    robot: RobotPose
    head: JointStateSample
    camera_position_m: Tuple[float, float, float]
    camera_axis: Tuple[float, float, float]
    people: Tuple[PersonTruth, ...]
    centre_person: Optional[str]
    speakers: Tuple[str, ...]

    def person(self, name: str) -> PersonTruth:
        for p in self.people:
            if p.name == name:
                return p
        raise KeyError(f"no person {name!r}; people: {[p.name for p in self.people]}")


class SimWorld:
    """A scenario running in simulation time; see the module docstring."""

    def __init__(self, scenario: Scenario, *, seed: int = 0, model_path: Optional[Path] = None,
                 render_images: bool = False) -> None:
        model = require_model(model_path)
        self.scenario = scenario
        self.render_images = bool(render_images)
        spec: CameraSpec = CAMERAS[scenario.camera.name]
        self.camera_spec = spec
        self.camera_model = CameraModel.for_camera(spec, scenario.camera.width_px, scenario.camera.height_px)
        with quiet_stdout():
            self._client = pb.connect(pb.DIRECT)
        try:
            self._setup(model, seed)
        except Exception:
            self.close()
            raise

    @classmethod
    def from_scenario(cls, path_or_name: Union[str, Path], *, seed: int = 0, model_path: Optional[Path] = None,
                      render_images: bool = False) -> "SimWorld":
        """Load a shipped scenario by name (``"one_person"``) or a YAML path, and build its world."""
        return cls(load_scenario(path_or_name), seed=seed, model_path=model_path, render_images=render_images)

    def _setup(self, model: Path, seed: int) -> None:
        sc = self.scenario
        c = self._client
        self._renderer = CameraRenderer(
            c, sc.camera.width_px, sc.camera.height_px, self.camera_model.hfov_rad, self.camera_model.vfov_rad,
            renderer=sc.camera.renderer,
        )
        with quiet_stdout():
            self.robot_id = pb.loadURDF(str(model), useFixedBase=True, physicsClientId=c)
        self._links: Dict[str, int] = {}
        self._joints: Dict[str, int] = {}
        for i in range(pb.getNumJoints(self.robot_id, physicsClientId=c)):
            info = pb.getJointInfo(self.robot_id, i, physicsClientId=c)
            self._joints[info[1].decode()] = i
            self._links[info[12].decode()] = i
        link_name, offset = CAMERA_LINKS[sc.camera.name]
        missing = [n for n in ("HeadYaw", "HeadPitch") if n not in self._joints] + (
            [] if link_name in self._links else [link_name]
        )
        if missing:
            raise ValueError(f"the model {model} lacks {missing}; rebuild it with tools/build_sim_model.py")
        self._camera_link = self._links[link_name]
        self._camera_offset = np.asarray(offset if offset is not None else (0.0, 0.0, 0.0), dtype=float)
        for joint, angle in ARM_REST_RAD.items():
            if joint in self._joints:
                pb.resetJointState(self.robot_id, self._joints[joint], angle, physicsClientId=c)
        self.scene = Scene(c, sc, seed=seed)
        self._renderer.set_shell(self.scene.shell)
        self._motions = [PersonMotion(p) for p in sc.people]
        start = sc.robot
        self.head = HeadPlant(initial=HeadPose(start.head_pitch_rad, start.head_yaw_rad))
        self.base = BasePlant(pose=RobotPose(0.0, start.x_m, start.y_m, start.theta_rad))
        face_rng, sound_rng = (np.random.default_rng(s) for s in np.random.SeedSequence(seed).spawn(2))
        self.face_detector = FaceDetectorStandIn(sc.face_detector, self.camera_model, face_rng)
        self.sound_localiser = SoundLocaliserStandIn(sc.sound, sound_rng)
        self._faces: DeliveryQueue[FaceFrame] = DeliveryQueue()
        self._sound: DeliveryQueue[SoundDirection] = DeliveryQueue()
        self._images: DeliveryQueue[CameraFrame] = DeliveryQueue()
        self.camera_period_s = 1.0 / sc.camera.rate_hz
        self._camera_index = 0  # next camera frame is at index * period
        self._sound_index = 1  # sound buffers end at index * period_s
        self.now_s = 0.0
        self._joint = self.head.step(0.0)
        self._pose = self.base.step(0.0)
        self._people: List[PersonState] = []
        self._apply_state(0.0)

    # -- lifecycle -----------------------------------------------------------------------------
    def close(self) -> None:
        """Disconnect pybullet and remove the scene's temporary textures."""
        scene = getattr(self, "scene", None)
        if scene is not None:
            scene.close()
        if getattr(self, "_client", None) is not None:
            try:
                pb.disconnect(physicsClientId=self._client)
            except pb.error:  # already gone
                pass
            self._client = None

    def __enter__(self) -> "SimWorld":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # -- commands ------------------------------------------------------------------------------
    def apply_head_goal(self, traj: HeadTrajectory) -> None:
        """Send a head goal to the head plant (it pre-empts the running one at ``traj.start_s``)."""
        self.head.set_trajectory(traj)

    def cancel_head(self, now_s: float) -> None:
        """Cancel the running head goal at ``now_s`` (the head holds where it is)."""
        self.step(now_s)
        self.head.cancel(now_s)

    def apply_base_command(self, cmd: BaseRotation, now_s: float) -> None:
        """Send a base command (displacement, velocity or stop) at ``now_s``."""
        self.step(now_s)
        self.base.command(cmd, now_s)

    def apply_decision(self, decision: Action, now_s: float) -> None:
        """Do what the controller decided, as the ROS node does: cancel (when no new goal replaces
        the running one), the new head goal, the base command."""
        self.step(now_s)
        apply_action(decision, self.head, self.base, now_s)

    def head_active(self, now_s: float) -> bool:
        return self.head.is_active(now_s)

    # -- time ----------------------------------------------------------------------------------
    def step(self, now_s: float) -> None:
        """Advance the world to ``now_s`` (seconds of simulation time; never backwards)."""
        if not math.isfinite(now_s):
            raise ValueError(f"`now_s` must be finite; got {now_s!r}")
        if now_s < self.now_s - 1e-12:
            raise ValueError(f"simulation time cannot go backwards: at {self.now_s:.6f} s, asked for {now_s:.6f} s")
        while True:
            t_camera = self._camera_index * self.camera_period_s
            t_sound = self._sound_index * self.scenario.sound.period_s
            t_next = min(t_camera, t_sound)
            if t_next > now_s + 1e-12:
                break
            if t_next > self.now_s:
                self._advance_to(t_next)
            if t_camera <= t_sound:
                self._camera_tick(t_camera)
                self._camera_index += 1
            else:
                self._sound_tick(t_sound)
                self._sound_index += 1
        if now_s > self.now_s:
            self._advance_to(now_s)

    def _advance_to(self, t_s: float) -> None:
        self._joint = self.head.step(t_s)
        self._pose = self.base.step(t_s)
        self.now_s = t_s
        self._apply_state(t_s)

    def _apply_state(self, t_s: float) -> None:
        c = self._client
        pb.resetBasePositionAndOrientation(
            self.robot_id, [self._pose.x_m, self._pose.y_m, 0.0], yaw_quaternion(self._pose.theta_rad), physicsClientId=c,
        )
        pb.resetJointState(self.robot_id, self._joints["HeadYaw"], self._joint.yaw_rad, physicsClientId=c)
        pb.resetJointState(self.robot_id, self._joints["HeadPitch"], self._joint.pitch_rad, physicsClientId=c)
        camera = self.camera_pose()
        self._people = [m.state_at(t_s, camera.position_m) for m in self._motions]
        self.scene.place_people(self._people)

    def _camera_tick(self, t_s: float) -> None:
        camera = self.camera_pose()
        frame = self.face_detector.detect(t_s, self._views(camera))
        if frame is not None:
            self._faces.push(t_s + self.scenario.face_detector.latency_s, frame)
        if self.render_images:
            self._images.push(t_s, self._renderer.render(t_s, camera.position_m, camera.rotation).frame)

    def _sound_tick(self, t_s: float) -> None:
        speakers = [
            (state.head_centre_m, motion.spec.voice_level)
            for state, motion in zip(self._people, self._motions)
            if state.speaking
        ]
        position, rotation = self.head_pose_world()
        heard = self.sound_localiser.hear(t_s, speakers, position, rotation)
        if heard is not None:
            self._sound.push(t_s + self.scenario.sound.latency_s, heard)

    # -- percepts ------------------------------------------------------------------------------
    def poll_faces(self, now_s: float) -> List[FaceFrame]:
        """Face frames whose delivery time has come by ``now_s`` (stamped with their capture time)."""
        return self._faces.pop_due(now_s)

    def poll_sound(self, now_s: float) -> List[SoundDirection]:
        """Sound directions whose delivery time has come by ``now_s``."""
        return self._sound.pop_due(now_s)

    def poll_images(self, now_s: float) -> List[CameraFrame]:
        """Camera frames rendered at the camera rate (only with ``render_images=True``)."""
        return self._images.pop_due(now_s)

    def joint_state(self) -> JointStateSample:
        """The head's joint state at the current simulation time."""
        return self._joint

    def robot_pose(self) -> RobotPose:
        """The base pose in the world at the current simulation time."""
        return self._pose

    def people(self) -> Tuple[PersonState, ...]:
        return tuple(self._people)

    # -- camera --------------------------------------------------------------------------------
    def camera_pose(self) -> CameraPose:
        """The camera's world pose now, from the URDF's forward kinematics (pybullet)."""
        position, rotation = self.link_pose_world(self._camera_link)
        return CameraPose(self.now_s, position + rotation @ self._camera_offset, rotation)

    def head_pose_world(self) -> Tuple[np.ndarray, np.ndarray]:
        """World position and rotation of the URDF ``Head`` link (on the head's joint axes)."""
        return self.link_pose_world(self._links["Head"])

    def link_pose_world(self, link_index: int) -> Tuple[np.ndarray, np.ndarray]:
        state = pb.getLinkState(self.robot_id, link_index, computeForwardKinematics=True, physicsClientId=self._client)
        rotation = np.array(pb.getMatrixFromQuaternion(state[5], physicsClientId=self._client)).reshape(3, 3)
        return np.array(state[4], dtype=float), rotation

    def link_index(self, name: str) -> int:
        """Index of a URDF link by name; ``KeyError`` naming it otherwise."""
        if name not in self._links:
            raise KeyError(f"the model has no link {name!r}")
        return self._links[name]

    def render(self) -> CameraFrame:
        """Render the camera view now, stamped with the current simulation time."""
        camera = self.camera_pose()
        return self._renderer.render(self.now_s, camera.position_m, camera.rotation).frame

    def render_with_mask(self) -> Rendered:
        """Render now with pybullet's segmentation mask (body id per pixel), for tests and debugging."""
        camera = self.camera_pose()
        return self._renderer.render(self.now_s, camera.position_m, camera.rotation, segmentation=True)

    @property
    def face_body_ids(self) -> Dict[str, int]:
        return {name: bodies.face_id for name, bodies in self.scene.people.items()}

    def _cast_rays(self, starts: np.ndarray, ends: np.ndarray) -> List[int]:
        results = pb.rayTestBatch(starts.tolist(), ends.tolist(), physicsClientId=self._client)
        return [int(r[0]) for r in results]

    def face_views(self) -> List[FaceView]:
        """How every person's face appears to the camera now (exact, before misses and noise)."""
        return self._views(self.camera_pose())

    def _views(self, camera: CameraPose) -> List[FaceView]:
        return view_faces(self._people, camera, self.camera_model, self.scenario.face_detector, self._cast_rays,
                          self.face_body_ids)

    # -- ground truth --------------------------------------------------------------------------
    def ground_truth(self, now_s: float) -> GroundTruth:
        """Who is where, who speaks, what the camera centre is on, at ``now_s`` (steps there first)."""
        self.step(now_s)
        camera = self.camera_pose()
        views = {v.name: v for v in self._views(camera)}
        hit = self._cast_rays(camera.position_m[None, :], (camera.position_m + FAR_M * camera.axis)[None, :])[0]
        centre = self.scene.body_owner.get(hit)
        people = []
        for state in self._people:
            v = views[state.name]
            people.append(PersonTruth(
                name=state.name, label=state.label, position_m=state.position_m,
                face_centre_m=tuple(float(x) for x in state.face_centre_m),  # type: ignore[arg-type]
                heading_rad=state.heading_rad, looking_at_robot=state.looking_at_robot, speaking=state.speaking,
                walking=state.walking, mutual_gaze=v.mutual_gaze, angle_from_axis_rad=v.angle_from_axis_rad,
                face_px=(v.x_px, v.y_px) if v.in_image else None, face_visible=v.detectable,
                distance_m=float(np.linalg.norm(state.face_centre_m - camera.position_m)),
            ))
        return GroundTruth(
            stamp_s=self.now_s, robot=self._pose, head=self._joint,
            camera_position_m=tuple(float(x) for x in camera.position_m),  # type: ignore[arg-type]
            camera_axis=tuple(float(x) for x in camera.axis),  # type: ignore[arg-type]
            people=tuple(people), centre_person=centre,
            speakers=tuple(s.name for s in self._people if s.speaking),
        )
