"""Scanning mode: look around at what is salient, people first, never twice at the same place in a row.

Per new camera image (D5.3 §3.8, §4.3): a bottom-up saliency map (``saliencyModel``, plus a motion
channel that is silent while the camera moves); every face of the current frame raises the
salience over its box (``faceSaliencyBoost``) so people win over objects; the attention memory
(:mod:`overt_attention.attention.memory`, world-fixed directions) subtracts habituation and blocks
inhibited places; pixels whose gaze target lies outside the scan range are dropped; then the
maximum wins (winner-take-all). At most one gaze shift per ``scanDwell`` seconds, and none while
the head still moves. The gaze request goes to the motion layer (no base turns: the scan range
is the head's).

Not every image is analysed: the one a shift is chosen from and the one the attended object is
measured on always are; between choices, at most one every ``ANALYSIS_PERIOD_S`` (the places seen
and not yet attended, and the motion channel, need no more). Every image ages the memory, and the
faces and the camera's motion are followed on every image.

Status: ``WORKING`` (wire 1) while scanning; ``SUCCESS`` (wire 2) from the first tick a face with
mutual gaze within ``engagementRadius`` is seen, until the mode is entered again (the original
latched it across modes, D7).
"""

from __future__ import annotations

import enum
import logging
import math
from collections import deque
from dataclasses import dataclass
from typing import Deque, List, Optional, Set, Tuple

import numpy as np

from ..perception.geometry import angles_from_direction, wrap_angle_rad
from ..attention.image_regions import colour_map
from ..attention.memory import AttentionMemory, MemoryConfig
from ..attention.object_attention import (
    ObjectAttentionSettings,
    SeenCandidates,
    attend_object,
    measure_on_arrival,
    remember_seen,
    select_winner,
)
from ..attention.proto_objects import ProtoObjectSettings
from ..settings.keys.scanning import ScanningSettings
from ..saliency import CombinedSaliency, MotionSaliency, SaliencyModel, make_saliency_model
from ..perception.resolve import Resolved, ResolvedImage
from ..types import Decision, FaceFrame, GazeRequest, HeadPose, ModeName, ModeStatus
from ..explanation.events import TargetChoice
from ..explanation.explain import DebugMaps
from .base import Mode, ModeRequest
from .scanning_choice import scan_choice
from .scanning_frame import FaceBox, FrameRays, ScanFrame, face_boxes

LOGGER = logging.getLogger(__name__)

#: How many of the latest shifts the mode keeps (for tests and the log; bounded in a long run).
SHIFTS_KEPT = 256

#: An image older than this (by its stamp) counts as no image: the camera has stopped.
IMAGE_MAX_AGE_S = 1.0
#: Head (or base) rotation between two frames above which the camera counts as moving.
STILL_TOLERANCE_RAD = math.radians(0.2)
#: Measured joint speed above which the head counts as moving.
STILL_JOINT_SPEED_RAD_S = 0.05
#: A face message stamped this little before an image still describes it (the same capture).
FACE_STAMP_TOLERANCE_S = 0.01
#: Between two new choices an image is analysed at most this often (seconds): the pending places
#: and the motion channel need no more (a person makes about three fixations a second); the image
#: a shift is chosen from, and the one the attended object is measured on, are always analysed.
ANALYSIS_PERIOD_S = 0.1
#: Inhibition of return of a person's face (seconds): people are looked at again sooner than
#: objects, about as the design's 50 frames did at the original's camera rate.
FACE_IOR_S = 2.0
#: Face labels remembered (when each was last seen, whether it is owed a look): the newest this many.
FACES_KEPT = 256


@dataclass(frozen=True)
class ScanFocus:
    """One gaze shift: what won, where (world yaw, pitch), the head goal and the winner's salience."""

    stamp_s: float
    decided_s: float
    label: str
    yaw_world_rad: float
    pitch_rad: float
    goal: HeadPose
    salience: float
    map_px: Tuple[int, int]


def make_scan_saliency(settings: ScanningSettings) -> SaliencyModel:
    """The configured static model, combined with the motion channel unless its weight is 0."""
    static = make_saliency_model(settings.saliency_model)
    if settings.motion_weight <= 0.0:
        return static
    return CombinedSaliency(static, MotionSaliency(map_width_px=static.map_width_px), motion_weight=settings.motion_weight)


class ScanState(str, enum.Enum):
    """The states of :class:`ScanningMode` (the value is the name used in logs and tests)."""

    WAITING = "waiting"
    """No usable image or head pose yet."""
    DWELLING = "dwelling"
    """Fixating the last winner (the dwell, the head still moving, or the face message awaited)."""
    READY = "ready"
    """A new winner is being chosen."""


class ScanningMode(Mode):
    """Scans by saliency with face priority, habituation and inhibition of return.

    States: ``waiting`` (no recent image, or the head pose at its capture time is unknown:
    ``waiting_for`` names the input) → ``ready`` (the next new image may shift the gaze) ⇄
    ``dwelling`` (a shift was made less than ``scanDwell`` ago, the head still moves by the joints
    or the motion layer, or the face detector's message about the latest image is still awaited,
    at most ``scanFaceWait``, before the first shift and while faces are around; images are
    still analysed every ``ANALYSIS_PERIOD_S`` and every image ages the memory).
    ``visitor_found_s`` latches the first qualifying mutual gaze until the next :meth:`enter`.
    """

    reads_images = True
    reads_faces = True
    #: Each new image steps the mode (30 Hz), each face message too; between them nothing changes
    #: but the clock, which only the end of a wait needs.
    quiet_rate_hz = 10.0

    name = ModeName.SCANNING
    initial_status = ModeStatus.WORKING

    def __init__(self, context, *, saliency_model: Optional[SaliencyModel] = None) -> None:
        super().__init__(context)
        self.settings = context.config.scanning
        people = context.config.social  # the percept age and engagement radius are shared with social
        self._percept_max_age_s, self._engagement_radius_m = people.percept_max_age_s, people.engagement_radius_m
        self.memory = AttentionMemory(MemoryConfig.from_settings(self.settings))
        patch_deg = self.settings.patch_radius_deg
        self.object_settings = ObjectAttentionSettings(ProtoObjectSettings(
            min_radius_deg=patch_deg, max_radius_deg=max(patch_deg, ProtoObjectSettings().max_radius_deg)))
        self.candidates = SeenCandidates()
        self.saliency = saliency_model if saliency_model is not None else make_scan_saliency(self.settings)
        self._frame_rays = FrameRays()
        self._reset()

    # -- lifecycle -----------------------------------------------------------------------------
    def _reset(self) -> None:
        self.memory.reset()
        self.candidates.reset()
        self.saliency.reset()
        self.state = ScanState.WAITING
        self.visitor_found_s: Optional[float] = None
        self.visitor_label = ""
        self.shifts: Deque[ScanFocus] = deque(maxlen=SHIFTS_KEPT)
        """Every gaze shift since entry, in order."""
        self.last_map: Optional[np.ndarray] = None
        """The final map of the last processed image (after boost, memory and range), for debugging."""
        self.last_head_moving = False
        self._last_capture: Optional[tuple] = None  # (stamp, head, heading) of the latest image
        self._moved_since_analysis = False
        self._frame: Optional[ScanFrame] = None
        self._faces_used: Optional[FaceFrame] = None
        self._faces_wait_since_s: Optional[float] = None
        self._next_shift_s = -math.inf
        self._last_now_s: Optional[float] = None
        self.target_choice: Optional[TargetChoice] = None
        """The last shift's winner and runner-up with their salience, for the events."""
        self._to_measure: Optional[Tuple[int, np.ndarray, float]] = None  # (entry id, aim, decided at)
        self._faces_seen_s: dict = {}  # face label -> when it was last in a face message
        #: Faces that came into view and have not been looked at since: no remembered place may
        #: suppress them (a region that grows over a person after they came back would otherwise).
        self._faces_owed: Set[str] = set()

    def enter(self, now_s: float, request: ModeRequest) -> None:
        self._reset()
        self.waiting_for = ()

    # -- the tick ------------------------------------------------------------------------------
    def step(self, seen: Resolved, now_s: float) -> Decision:
        if self._last_now_s is not None and now_s < self._last_now_s:
            LOGGER.warning("scanning: time went backwards (%.3f s -> %.3f s); scan restarted", self._last_now_s, now_s)
            self._reset()
        self._last_now_s = now_s
        self._check_visitor(seen, now_s)
        status = ModeStatus.SUCCESS if self.visitor_found_s is not None else ModeStatus.WORKING
        image = seen.image
        if image is None or now_s - image.stamp_s > IMAGE_MAX_AGE_S:
            self.waiting_for = ("Camera",)
            self.state = ScanState.WAITING
            return Decision(status, reason="scanning: waiting for a camera image")
        if image.capture.head is None:
            self.waiting_for = ("JointStates",)
            self.state = ScanState.WAITING
            return Decision(status, reason="scanning: waiting for the head's joint states")
        self.waiting_for = ()
        if self._last_capture is None or image.stamp_s > self._last_capture[0]:
            self.last_head_moving = self._camera_moving(image, seen)
            self._moved_since_analysis = self._moved_since_analysis or self.last_head_moving
            self._last_capture = (image.stamp_s, image.capture.head, image.capture.heading_rad)
            if not self._analysis_wanted(image, now_s):
                self._skip(seen, image)
                return Decision(status)
            self._frame = self._analyse(seen, image, self._moved_since_analysis)
            self._moved_since_analysis = False
            return self._select(seen, now_s, status, fresh=True)
        if seen.percepts.faces is self._faces_used and (
                self._faces_wait_since_s is None or now_s - self._faces_wait_since_s < self.settings.face_wait_s):
            return Decision(status)  # nothing new, and no wait for the face detector ends: nothing to decide
        return self._select(seen, now_s, status, fresh=False)

    # -- visitor -------------------------------------------------------------------------------
    def _check_visitor(self, seen: Resolved, now_s: float) -> None:
        frame = seen.faces
        if self.visitor_found_s is not None or frame is None:
            return
        if now_s - frame.stamp_s > self._percept_max_age_s:
            return
        for person in frame.faces:
            if person.engaged(self._engagement_radius_m):
                self.visitor_found_s = now_s
                self.visitor_label = person.face.label
                LOGGER.info("scanning: visitor found: face %s with mutual gaze at %.2f m", person.face.label,
                            person.distance_m)
                return

    # -- one image -----------------------------------------------------------------------------
    def _analysis_wanted(self, image: ResolvedImage, now_s: float) -> bool:
        """Whether this new image is analysed: when a shift may be chosen from it or the attended
        object is to be measured on it, and otherwise at most every ``ANALYSIS_PERIOD_S`` (the
        pending places and the motion channel need no more)."""
        if self._frame is None or now_s >= self._next_shift_s or self._to_measure is not None:
            return True
        return image.stamp_s - self._frame.stamp_s >= ANALYSIS_PERIOD_S - 1e-6

    def _analyse(self, seen: Resolved, image: ResolvedImage, moving: bool) -> "ScanFrame":
        """Saliency and viewing rays of a new image (``moving``: the camera moved since the last one
        analysed); ages the memory by one frame."""
        head, heading = image.capture.head, image.capture.heading_rad
        saliency = self.saliency.compute(image.frame.pixels, stamp_s=image.stamp_s, head_moving=moving)
        model = image.model
        rays_world, reachable = self._frame_rays.of(model, saliency.shape, head, heading, seen.offsets_rad,
                                                    (self.settings.yaw_range_rad, self.settings.pitch_range_rad))
        self.memory.observe_frame(image.stamp_s)
        return ScanFrame(image.stamp_s, image.frame.width_px, image.frame.height_px, head, heading, model, moving,
                         saliency, rays_world, reachable, image)

    def _skip(self, seen: Resolved, image: ResolvedImage) -> None:
        """A new image not analysed: it ages the memory all the same (frame-counted memory), and its
        faces are followed, so that one in view all along never "comes into view"."""
        self.memory.observe_frame(image.stamp_s)
        boxes = face_boxes(seen, image, self._frame.saliency.shape, self._percept_max_age_s)
        self._release_returning_faces(boxes, image.stamp_s)
        self.state = ScanState.DWELLING

    def _select(self, seen: Resolved, now_s: float, status: ModeStatus, fresh: bool) -> Decision:
        """Face boost, memory and range on the latest image's map; the winner, when a shift is due.
        ``fresh``: the image was analysed on this tick (else new faces came for the last one)."""
        frame = self._frame
        percepts = seen.percepts
        self._faces_used = percepts.faces
        boxes = face_boxes(seen, frame.image, frame.saliency.shape, self._percept_max_age_s)
        self._release_returning_faces(boxes, frame.stamp_s)
        boosted = frame.saliency.copy()
        for box in boxes:
            boosted[box.rows[0]:box.rows[1], box.cols[0]:box.cols[1]] += np.float32(self.settings.face_boost)
        motion = self.context.motion
        head_busy = frame.moving or (motion is not None and motion.active(now_s))
        if self._to_measure is not None and not head_busy and frame.stamp_s > self._to_measure[2]:
            entry_id, aim, _ = self._to_measure
            measure_on_arrival(self.memory, entry_id, aim, boosted, frame.rays_world, self.object_settings.proto,
                               self._colours(frame), self.object_settings.regions)
            self._to_measure = None
        dwelling = now_s < self._next_shift_s or head_busy
        if dwelling and not fresh:
            self.state = ScanState.DWELLING  # new faces on an image already analysed: nothing to choose yet
            return Decision(status)
        final = self.memory.suppress(boosted, frame.rays_world)
        final[~frame.reachable] = 0.0
        self.last_map = final
        if fresh and not head_busy:
            self.candidates.update(final, frame.saliency, frame.rays_world, frame.reachable, self.memory,
                                   self.object_settings, frame.stamp_s)

        if dwelling:
            self.state = ScanState.DWELLING
            return Decision(status)
        faces = percepts.faces
        faces_in = faces is not None and faces.stamp_s >= frame.stamp_s - FACE_STAMP_TOLERANCE_S
        # The detector sends no message for an image without faces: wait only when it may still come,
        # i.e. before the first shift and while faces were seen recently.
        faces_around = not self.shifts or (
            faces is not None and frame.stamp_s - faces.stamp_s <= self._percept_max_age_s)
        if not faces_in and faces_around:
            if self._faces_wait_since_s is None:
                self._faces_wait_since_s = now_s
            if now_s - self._faces_wait_since_s < self.settings.face_wait_s:
                self.state = ScanState.DWELLING
                return Decision(status)  # the face detector's message about this image may be on its way
        self._faces_wait_since_s = None
        self.state = ScanState.READY
        while True:
            final, (row, col), salience, new = select_winner(self.memory, boosted, frame.saliency, frame.rays_world,
                                                             frame.reachable, self.object_settings)
            self.last_map = final
            if new:
                return self._shift(seen, frame, (row, col), salience, boxes, now_s, status)
            earlier = self.candidates.best()
            if earlier is not None:
                return self._shift_back(seen, frame, earlier[0], earlier[1], now_s, status)
            if not self.memory.forget_oldest(frame.rays_world[frame.reachable]):
                break
        if salience <= 0.0:
            return self._into_range(frame.head, now_s, status)
        return self._shift(seen, frame, (row, col), salience, boxes, now_s, status)

    def _into_range(self, head: HeadPose, now_s: float, status: ModeStatus) -> Decision:
        """Nothing salient within the scan range is in view: a head left outside the range (by the
        mode before, or by a hand) is brought to the range's nearest pose, where the range is in
        view, instead of waiting there for ever."""
        if self.settings.contains(head, math.radians(0.5)):
            return Decision(status, reason="scanning: nothing salient within the scan range")
        goal = self.settings.clamp(head)
        self._next_shift_s = now_s + self.settings.dwell_s
        self.state = ScanState.DWELLING
        return Decision(status, gaze=GazeRequest(goal, allow_base=False),
                        reason=(f"scanning: the scan range is out of view; back into it, yaw "
                                f"{math.degrees(goal.yaw_rad):.1f} deg, pitch {math.degrees(goal.pitch_rad):.1f} deg"))

    def _release_returning_faces(self, boxes: List["FaceBox"], stamp_s: float) -> None:
        """A face that comes into view (not in any face message for longer than ``perceptMaxAge``)
        is a new sight, owed a look: remembered places where it is are released, then and on every
        image until it is looked at, so people are looked at again before objects each time they
        come into view."""
        for box in boxes:
            label = box.face.label
            last = self._faces_seen_s.get(label)
            if last is None or stamp_s - last > self._percept_max_age_s:
                self._faces_owed.add(label)
            if label in self._faces_owed:
                while True:
                    entry_id = self.memory.entry_at(box.direction_world)
                    if entry_id is None or not self.memory.forget_entry(entry_id):
                        break
            self._faces_seen_s[label] = stamp_s
        if len(self._faces_seen_s) > FACES_KEPT:  # bounded: the labels seen longest ago are dropped
            for label in sorted(self._faces_seen_s, key=self._faces_seen_s.get)[:len(self._faces_seen_s) - FACES_KEPT]:
                del self._faces_seen_s[label]
                self._faces_owed.discard(label)

    def _shift_back(self, seen: Resolved, frame: "ScanFrame", direction: np.ndarray, salience: float,
                    now_s: float, status: ModeStatus) -> Decision:
        """A gaze shift to a salient place seen earlier and not attended yet (a far target)."""
        goal = self.settings.clamp(seen.head_pose(seen.visual_gaze(direction)))
        entry_id = remember_seen(self.memory, direction, frame.rays_world, self.object_settings.proto)
        self._to_measure = (entry_id, direction, now_s)
        yaw_world, pitch = angles_from_direction(direction)
        return self._record_shift(ScanFocus(frame.stamp_s, now_s, "seen earlier", yaw_world, pitch, goal, salience,
                                            (-1, -1)), now_s, status)

    def _record_shift(self, focus: "ScanFocus", now_s: float, status: ModeStatus) -> Decision:
        self.shifts.append(focus)
        self._next_shift_s = now_s + self.settings.dwell_s
        self.state = ScanState.DWELLING
        goal = focus.goal
        reason = (f"scanning: {focus.label}, salience {focus.salience:.2f}, yaw {math.degrees(goal.yaw_rad):.1f} deg, "
                  f"pitch {math.degrees(goal.pitch_rad):.1f} deg")
        return Decision(status, gaze=GazeRequest(goal, allow_base=False), reason=reason)

    def _shift(self, seen: Resolved, frame: "ScanFrame", winner: Tuple[int, int], salience: float,
               boxes: List[FaceBox], now_s: float, status: ModeStatus) -> Decision:
        row, col = winner
        map_shape = frame.saliency.shape
        box = next((b for b in boxes if b.rows[0] <= row < b.rows[1] and b.cols[0] <= col < b.cols[1]), None)
        attended = attend_object(self.memory, self.last_map, winner, frame.rays_world, self.object_settings.proto,
                                 label=f"face {box.face.label}" if box is not None else f"map ({row}, {col})",
                                 ior_time_s=FACE_IOR_S if box is not None else None,
                                 colours=self._colours(frame), regions=self.object_settings.regions,
                                 reachable=frame.reachable)
        if box is not None:
            self._faces_owed.discard(box.face.label)
            gaze = box.person.gaze
            direction = box.direction_world
            label = f"face {box.face.label}"
        else:
            aim_row, aim_col = attended.aim_rc
            x_px = (aim_col + 0.5) * frame.width_px / map_shape[1]
            y_px = (aim_row + 0.5) * frame.height_px / map_shape[0]
            gaze = seen.visual_gaze(frame.image.pixel_ray_world(x_px, y_px))
            direction = attended.aim_world
            label = f"pixel ({x_px:.0f}, {y_px:.0f})"
        goal = self.settings.clamp(seen.head_pose(gaze))
        yaw_world, pitch = angles_from_direction(direction)
        self.target_choice = scan_choice(self.last_map, self.memory.config.patch_radius_deg, label, salience,
                                         direction, boxes, frame.rays_world)
        return self._record_shift(ScanFocus(frame.stamp_s, now_s, label, yaw_world, pitch, goal, salience, winner),
                                  now_s, status)

    def _colours(self, frame: "ScanFrame") -> Optional[np.ndarray]:
        """The frame's image in CIELAB at the map's size, for the object's extent (None when not used);
        made only for the images a shift is chosen or an object measured on."""
        if self.object_settings.regions is None:
            return None
        return colour_map(frame.image.frame.pixels, frame.saliency.shape)

    @property
    def analysed_s(self) -> Optional[float]:
        """The capture time of the last image analysed (None: none since entry)."""
        return None if self._frame is None else self._frame.stamp_s

    @property
    def debug_maps(self) -> Optional[DebugMaps]:
        """The latest image's saliency, the map the winner is taken from, habituation and inhibition."""
        frame = self._frame
        if frame is None or self.last_map is None:
            return None
        penalty, blocked = self.memory.render(frame.rays_world)
        shift = self.shifts[-1] if self.shifts else None
        winner = (shift.map_px[1] + 0.5, shift.map_px[0] + 0.5) if shift is not None else None
        return DebugMaps(saliency=frame.saliency, attention=self.last_map, habituation=penalty, inhibited=blocked,
                         winner_px=winner)

    # -- helpers -------------------------------------------------------------------------------
    def _camera_moving(self, image: ResolvedImage, seen: Resolved) -> bool:
        """Whether the camera moved while the image was taken (joint speed) or since the previous image.

        The previous image's pose is the pose history's answer now (the resolve stage's), else the
        one kept when it came.
        """
        joints = seen.percepts.joints
        if joints is not None and abs(joints.stamp_s - image.stamp_s) <= IMAGE_MAX_AGE_S:
            if max(abs(joints.pitch_vel_rad_s), abs(joints.yaw_vel_rad_s)) > STILL_JOINT_SPEED_RAD_S:
                return True
        if self._last_capture is None:
            return False
        previous_s, before, heading_before = self._last_capture
        if image.previous is not None and image.previous.stamp_s == previous_s:
            before, heading_before = image.previous.head, image.previous.heading_rad
        head, heading = image.capture.head, image.capture.heading_rad
        if before is not None and max(abs(before.pitch_rad - head.pitch_rad),
                                      abs(before.yaw_rad - head.yaw_rad)) > STILL_TOLERANCE_RAD:
            return True
        return heading_before is not None and abs(wrap_angle_rad(heading - heading_before)) > STILL_TOLERANCE_RAD
