"""Explaining the core's choices, tick by tick: its events, its focus, and what the debug images show.

:class:`AttentionObserver` sits beside the controller (it only reads what a tick produced) and
keeps the focus of attention as a direction in the world frame, so it can be drawn in any camera
image, whatever the head and the base did since. The shells (ROS, the replay) call
:meth:`AttentionObserver.observe` after every tick and publish or print what it returns; rendering
(:mod:`overt_attention.explanation.debug_images`) happens only when someone looks.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Dict, List, Mapping, Optional, Tuple

import numpy as np

from .debug_images import CameraOverlay, FaceMark, focus_in_image
from .events import AttentionEvent, EventTracker, TargetChoice, TickRecord, Vector3, gaze_direction_world
from ..perception.geometry import CameraModel, head_rotation
from ..types import Action, CameraFrame, FaceFrame, HeadPose, ModeName, ModeStatus, SoundDirection

#: A gaze target with no known distance is shown this far away (metres) on the gaze-target topic.
DEFAULT_TARGET_DISTANCE_M = 2.0


@dataclass(frozen=True)
class Focus:
    """Where the core last decided to look: a unit direction in the world frame, from ``since_s``."""

    direction_world: Vector3
    since_s: float
    distance_m: Optional[float] = None
    target_id: str = ""


def camera_angles_of(direction_world: Vector3, head: HeadPose, heading_rad: float) -> Tuple[float, float]:
    """(dyaw, dpitch) of a world direction from the camera axis, for the head at ``head``.

    The camera's offset from the head joints is left out (a far target): what matters for drawing
    is the direction, and the error is under a degree beyond a metre.
    """
    c, s = math.cos(heading_rad), math.sin(heading_rad)
    x, y, z = direction_world
    in_base = np.array([c * x + s * y, -s * x + c * y, z])
    in_head = head_rotation(head).T @ in_base
    return math.atan2(in_head[1], in_head[0]), math.atan2(-in_head[2], math.hypot(in_head[0], in_head[1]))


def target_point_world(focus: Focus, head_position_world: Vector3) -> Vector3:
    """The point looked at: along the focus from the head, at the target's distance (or the default)."""
    distance = focus.distance_m if focus.distance_m and math.isfinite(focus.distance_m) else DEFAULT_TARGET_DISTANCE_M
    return tuple(float(p + distance * d) for p, d in zip(head_position_world, focus.direction_world))  # type: ignore[return-value]


@dataclass(frozen=True)
class DebugMaps:
    """The maps a mode can show: saliency, and the attention map with habituation and inhibition.

    ``winner_px`` is in the maps' pixels (x, y); all arrays have the same (H, W) shape.
    """

    saliency: Optional[np.ndarray] = None
    attention: Optional[np.ndarray] = None
    habituation: Optional[np.ndarray] = None
    inhibited: Optional[np.ndarray] = None
    winner_px: Optional[Tuple[float, float]] = None


@dataclass(frozen=True)
class Observation:
    """What one tick explains: its events and the focus after it (None: no target yet)."""

    events: Tuple[AttentionEvent, ...]
    focus: Optional[Focus]


class AttentionObserver:
    """Follows the ticks: events (see :mod:`overt_attention.explanation.events`) and the focus as a world direction."""

    def __init__(self, stale_after_s: Optional[Mapping[str, float]] = None) -> None:
        self._tracker = EventTracker(stale_after_s)
        self.focus: Optional[Focus] = None
        self.choice: Optional[TargetChoice] = None
        self._mode: Optional[ModeName] = None

    def observe(self, tick: TickRecord, heading_rad: float) -> Observation:
        """Take in one tick; ``heading_rad`` is the base heading the decision's angles are relative to."""
        if tick.mode is not self._mode:
            self._mode, self.focus, self.choice = tick.mode, None, None
        if tick.choice is not None:
            self.choice = tick.choice
        self._update_focus(tick.decision, tick.now_s, heading_rad)
        return Observation(tuple(self._tracker.observe(tick)), self.focus)

    def _update_focus(self, decision: Action, now_s: float, heading_rad: float) -> None:
        if decision.gaze is not None:
            pose = decision.gaze.pose
        elif decision.head is not None:
            pose = decision.head.final
        else:
            return
        winner = self.choice.winner if self.choice is not None else None
        direction = gaze_direction_world(pose, heading_rad)
        distance = winner.distance_m if winner is not None else None
        self.focus = Focus(direction, now_s, distance, winner.target_id if winner else "")

    def close(self, now_s: float, mode: ModeName) -> List[AttentionEvent]:
        return self._tracker.close(now_s, mode)

    # -- what the camera image shows ---------------------------------------------------------
    def camera_overlay(self, frame: CameraFrame, camera: CameraModel, head_at_capture: HeadPose,
                       heading_at_capture_rad: float, *, mode: ModeName, status: ModeStatus,
                       faces: Optional[FaceFrame] = None, face_image_size: Optional[Tuple[int, int]] = None,
                       sound: Optional[SoundDirection] = None, max_age_s: float = 1.0) -> CameraOverlay:
        """The overlay of ``frame``: the focus projected with the head pose and heading at its capture,
        the faces of a face message at most ``max_age_s`` older or newer than the image (with the
        choice's scores), and the voice direction of a sound as recent."""
        focus_px = None
        if self.focus is not None:
            dyaw, dpitch = camera_angles_of(self.focus.direction_world, head_at_capture, heading_at_capture_rad)
            focus_px = focus_in_image(dyaw, dpitch, camera)
        marks: Tuple[FaceMark, ...] = ()
        if faces is not None and abs(faces.stamp_s - frame.stamp_s) <= max_age_s:
            marks = self._face_marks(faces, camera, face_image_size)
        voice_x = voice_deg = None
        if sound is not None and abs(sound.stamp_s - frame.stamp_s) <= max_age_s:
            x, _ = camera.angles_to_pixel(sound.azimuth_rad, 0.0)
            voice_deg = math.degrees(sound.azimuth_rad)
            voice_x = float(x) if math.isfinite(x) else None
        note = f"target {self.focus.target_id}" if self.focus is not None and self.focus.target_id else ""
        return CameraOverlay(mode=mode.value, status=status.value, focus_px=focus_px, faces=marks,
                             voice_x_px=voice_x, voice_azimuth_deg=voice_deg, note=note)

    def _face_marks(self, faces: FaceFrame, camera: CameraModel,
                    face_image_size: Optional[Tuple[int, int]]) -> Tuple[FaceMark, ...]:
        sx = sy = 1.0
        if face_image_size is not None:
            sx, sy = camera.width_px / face_image_size[0], camera.height_px / face_image_size[1]
        scores: Dict[str, float] = {}
        chosen = ""
        if self.choice is not None:
            for target in (self.choice.winner, self.choice.runner_up):
                if target is not None:
                    scores[target.target_id] = target.score
            chosen = self.choice.winner.target_id if self.choice.winner is not None else ""
        marks = []
        for face in faces.faces:
            ids = (face.label, f"face {face.label or '?'}")  # a mode's target id is the label or "face LABEL"
            score = next((scores[i] for i in ids if i in scores), math.nan)
            marks.append(FaceMark(face.x_px * sx, face.y_px * sy, face.width_px * sx, face.height_px * sy, face.label,
                                  score, chosen=bool(chosen) and chosen in ids))
        return tuple(marks)


def _motion_text(decision: Action) -> str:
    parts = []
    if decision.head is not None:
        final = decision.head.final
        parts.append(f"head -> pitch {math.degrees(final.pitch_rad):.1f} yaw {math.degrees(final.yaw_rad):.1f} deg "
                     f"in {decision.head.duration_s:.2f} s")
    elif decision.cancel_head:
        parts.append("head goal cancelled")
    base = decision.base
    if base is not None:
        if base.stop:
            parts.append("base stop")
        elif base.angle_rad is not None:
            parts.append(f"base turn {math.degrees(base.angle_rad):+.1f} deg")
        elif base.angular_vel_rad_s is not None:
            parts.append(f"base {math.degrees(base.angular_vel_rad_s):+.1f} deg/s")
    return ", ".join(parts) or "no motion"


def decision_line(now_s: float, mode: ModeName, decision: Action, choice: Optional[TargetChoice],
                  ages_s: Mapping[str, Optional[float]], *, max_candidates: int = 4) -> str:
    """One terminal line per decision: candidates with scores, the winner and why, the motion, percept ages."""
    parts = [f"{now_s:.3f} {mode.value}"]
    if choice is not None and choice.candidates:
        shown = ", ".join(f"{c.target_id} {c.score:.2f}" for c in choice.candidates[:max_candidates])
        more = len(choice.candidates) - max_candidates
        parts.append(f"candidates {shown}" + (f" (+{more})" if more > 0 else ""))
    if choice is not None and choice.winner is not None:
        parts.append(f"winner {choice.winner.target_id}")
    if decision.reason:
        parts.append(decision.reason)
    parts.append(_motion_text(decision))
    ages = ", ".join(f"{name} {'-' if age is None else f'{age:.2f}s'}" for name, age in ages_s.items())
    if ages:
        parts.append(f"ages {ages}")
    return " | ".join(parts)


def overlay_for_frame(observer: AttentionObserver, frame: CameraFrame, resolver, percepts, *, mode: ModeName,
                      status: ModeStatus, face_image_size: Optional[Tuple[int, int]] = None) -> CameraOverlay:
    """The overlay of ``frame`` with the head pose and heading of its capture.

    ``resolver`` is the controller's :class:`~overt_attention.perception.resolve.Resolver` (camera, pose
    history); ``percepts`` the snapshot whose faces and sound are drawn. Without history at the
    capture time the latest measurement stands in.
    """
    camera = resolver.camera_model(frame.width_px, frame.height_px)
    capture = resolver.capture(frame.stamp_s, percepts, resolver.heading_now_rad(percepts))
    head_pose = capture.head if capture.head is not None else HeadPose(0.0, 0.0)
    return observer.camera_overlay(frame, camera, head_pose, capture.heading_rad, mode=mode, status=status,
                                   faces=percepts.faces, face_image_size=face_image_size, sound=percepts.sound)

