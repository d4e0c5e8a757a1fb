"""People in the simulated room: where they are, which way they face and look, when they speak.

Pure geometry on simulation time, no pybullet: :meth:`PersonMotion.state_at` gives a person's
:class:`PersonState` at any time, deterministically. Body dimensions are those of an average adult
scaled by the person's height.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import List, Tuple

import numpy as np

from ..perception.geometry import wrap_angle_rad
from .scenario import PersonSpec, interval_contains

#: Head sphere radius (m); the face quad sits on the front of it.
HEAD_RADIUS_M = 0.10
#: Size of the face picture (width, height) in metres.
FACE_SIZE_M = (0.16, 0.21)
#: Height of the head centre below the top of the head (m).
HEAD_CENTRE_BELOW_TOP_M = 0.12
#: How far in front of the head centre the face quad lies (m).
FACE_FORWARD_M = HEAD_RADIUS_M + 0.005
#: Body (torso and legs) radius (m).
BODY_RADIUS_M = 0.18


@dataclass(frozen=True)
class PersonState:
    """One person at one instant (world frame, metres and radians).

    ``gaze_dir`` is the unit vector the face points along (the face quad's normal); ``face_up`` the
    unit vector from the chin towards the forehead, in the face plane.
    """

    name: str
    label: str
    position_m: Tuple[float, float]
    heading_rad: float
    head_centre_m: np.ndarray
    face_centre_m: np.ndarray
    gaze_dir: np.ndarray
    face_up: np.ndarray
    looking_at_robot: bool
    speaking: bool
    walking: bool


class PersonMotion:
    """The scripted motion of one person (see :class:`overt_attention.sim.scenario.PersonSpec`)."""

    def __init__(self, spec: PersonSpec) -> None:
        self.spec = spec
        points = [spec.position_m] + (list(spec.path.waypoints_m) if spec.path else [])
        if spec.path is not None and spec.path.repeat == "loop":
            points.append(spec.position_m)
        self._points = np.array(points, dtype=float)
        seg = np.diff(self._points, axis=0)
        self._seg_len = np.hypot(seg[:, 0], seg[:, 1]) if len(seg) else np.zeros(0)
        self._cum = np.concatenate([[0.0], np.cumsum(self._seg_len)])
        self.path_length_m = float(self._cum[-1])

    # -- where -------------------------------------------------------------------------------
    def _arc_length(self, t_s: float) -> Tuple[float, bool]:
        """Distance walked along the polyline at ``t_s`` and whether the person moves then."""
        path = self.spec.path
        total = self.path_length_m
        if path is None or total <= 0.0 or t_s <= path.start_s:
            return 0.0, False
        s = (t_s - path.start_s) * path.speed_m_s
        if path.repeat == "once":
            return min(s, total), s < total
        if path.repeat == "loop":
            return math.fmod(s, total), True
        period = 2.0 * total
        s = math.fmod(s, period)
        return (s if s <= total else period - s), True

    def _point_and_direction(self, s: float, backwards: bool) -> Tuple[np.ndarray, float]:
        if len(self._seg_len) == 0:
            return self._points[0].copy(), math.nan
        i = int(np.searchsorted(self._cum, s, side="right") - 1)
        i = min(max(i, 0), len(self._seg_len) - 1)
        # Skip zero-length segments for the direction.
        j = i
        while j < len(self._seg_len) - 1 and self._seg_len[j] <= 1e-12:
            j += 1
        frac = 0.0 if self._seg_len[i] <= 1e-12 else (s - self._cum[i]) / self._seg_len[i]
        point = self._points[i] + min(max(frac, 0.0), 1.0) * (self._points[i + 1] - self._points[i])
        d = self._points[j + 1] - self._points[j]
        heading = math.atan2(d[1], d[0]) if np.hypot(*d) > 1e-12 else math.nan
        if backwards and math.isfinite(heading):
            heading = wrap_angle_rad(heading + math.pi)
        return point, heading

    def _walking_backwards(self, t_s: float) -> bool:
        path = self.spec.path
        if path is None or path.repeat != "back_and_forth" or t_s <= path.start_s or self.path_length_m <= 0:
            return False
        s = math.fmod((t_s - path.start_s) * path.speed_m_s, 2.0 * self.path_length_m)
        return s > self.path_length_m

    # -- everything --------------------------------------------------------------------------
    def state_at(self, t_s: float, robot_head_m: np.ndarray) -> PersonState:
        """The person at ``t_s``; ``robot_head_m`` (world, m) is where a look at the robot goes."""
        spec = self.spec
        s, walking = self._arc_length(t_s)
        point, path_heading = self._point_and_direction(s, self._walking_backwards(t_s))
        to_robot = np.asarray(robot_head_m, dtype=float)[:2] - point
        robot_heading = math.atan2(to_robot[1], to_robot[0])
        if spec.facing == "robot":
            heading = robot_heading
        elif spec.facing == "path":
            heading = path_heading if math.isfinite(path_heading) else robot_heading
        else:
            heading = float(spec.facing)
        head_centre = np.array([point[0], point[1], spec.height_m - HEAD_CENTRE_BELOW_TOP_M])
        looking = interval_contains(spec.looks_at, t_s)
        if looking:
            gaze = np.asarray(robot_head_m, dtype=float) - head_centre
            norm = float(np.linalg.norm(gaze))
            gaze = gaze / norm if norm > 1e-9 else np.array([math.cos(heading), math.sin(heading), 0.0])
        else:
            gaze = np.array([math.cos(heading), math.sin(heading), 0.0])
        up = np.array([0.0, 0.0, 1.0]) - gaze[2] * gaze
        up = up / np.linalg.norm(up)
        face_centre = head_centre + FACE_FORWARD_M * gaze
        return PersonState(
            name=spec.name,
            label=spec.label,
            position_m=(float(point[0]), float(point[1])),
            heading_rad=heading,
            head_centre_m=head_centre,
            face_centre_m=face_centre,
            gaze_dir=gaze,
            face_up=up,
            looking_at_robot=looking,
            speaking=interval_contains(spec.speaks, t_s),
            walking=walking,
        )


def face_corners_m(state: PersonState) -> np.ndarray:
    """The four corners (4, 3) of the face quad: top-left, top-right, bottom-right, bottom-left.

    Left and right are the image's left and right as seen by someone facing the person.
    """
    right_of_viewer = np.cross(state.face_up, state.gaze_dir)  # the person's own left
    half_w, half_h = FACE_SIZE_M[0] / 2, FACE_SIZE_M[1] / 2
    c = state.face_centre_m
    corners: List[np.ndarray] = [
        c - half_w * right_of_viewer + half_h * state.face_up,
        c + half_w * right_of_viewer + half_h * state.face_up,
        c + half_w * right_of_viewer - half_h * state.face_up,
        c - half_w * right_of_viewer - half_h * state.face_up,
    ]
    return np.array(corners)
