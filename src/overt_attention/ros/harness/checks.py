"""The harness's verdicts: pure functions of what was recorded while a mode ran.

Each check takes time-stamped samples (seconds on one clock) and returns a :class:`ModeResult` with
the figures it measured, so the report says why a mode passed or failed, not only that it did.
Thresholds are the behaviour the design asks for, with margins for a real robot's noise.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np

from ...perception.geometry import CameraSpec, axis_miss_angle_rad, world_to_base
from ...types import HeadPose, RobotPose

PASSED, FAILED, SKIPPED = "PASSED", "FAILED", "SKIPPED"

#: (time_s, pitch_rad, yaw_rad) of the head, from the joint states.
HeadSample = Tuple[float, float, float]

#: Disabled: the head must rest within this of the centre pose and move less than STILL_DEG.
CENTRE_TOLERANCE_DEG = 2.0
STILL_DEG = 0.5
#: Location: the largest angle between the camera axis and the point once settled.
LOCATION_TOLERANCE_DEG = 2.0
#: Scanning: the head must sweep at least this much yaw, and stay this close to its ranges.
SCAN_MIN_SWEEP_DEG = 10.0
SCAN_RANGE_MARGIN_DEG = 1.0
SCAN_ENTER_S = 3.0
#: Social: the head must turn at least this much toward a stimulus within the response time.
SOCIAL_MIN_TURN_DEG = 2.0
SOCIAL_RESPONSE_S = 1.5
SOCIAL_MIN_CORRECT_FRACTION = 0.8
#: Faces this close to the image centre (fraction of the width) give no direction to check.
SOCIAL_CENTRE_DEAD_BAND = 0.1
#: Seeking: sightings further apart than this break a run of one face (the node's own rule).
SEEK_GAP_S = 0.5
#: Seeking: a run this much shorter than the confirmation time still qualifies (a sighting period
#: of the face node and the delivery of the result).
SEEK_TIMING_SLACK_S = 0.15


@dataclass
class ModeResult:
    """One block of the report."""

    mode: str
    verdict: str
    figures: Dict[str, str] = field(default_factory=dict)
    notes: List[str] = field(default_factory=list)


def _window(samples: Sequence[HeadSample], start_s: float, end_s: float) -> List[HeadSample]:
    return [s for s in samples if start_s <= s[0] <= end_s]


def _head_degrees(mode: str, samples: Sequence[HeadSample], start_s: float, end_s: float, what: str):
    """(result so far, pitch deg, yaw deg) over the window; the arrays are None when too few samples."""
    window = _window(samples, start_s, end_s)
    result = ModeResult(mode, FAILED, {"samples": str(len(window))})
    if len(window) < 5:
        result.notes.append(f"too few joint states {what}")
        return result, window, None, None
    return result, window, np.degrees([s[1] for s in window]), np.degrees([s[2] for s in window])


def _verdict(ok: bool) -> str:
    return PASSED if ok else FAILED


def check_service(mode: str, answer: Optional[int]) -> Optional[ModeResult]:
    """A failed or refused set_mode call fails the mode before any behaviour is looked at."""
    if answer == 1:
        return None
    result = ModeResult(mode, FAILED, {"set_mode answer": str(answer)})
    result.notes.append("set_mode did not answer 1")
    return result


def check_disabled(samples: Sequence[HeadSample], centre: HeadPose, settle_end_s: float, end_s: float) -> ModeResult:
    """Disabled centres the head and keeps it still over [settle_end_s, end_s]."""
    result, _, pitch, yaw = _head_degrees("disabled", samples, settle_end_s, end_s, "in the still window")
    if pitch is None:
        return result
    off_deg = float(max(np.max(np.abs(pitch - math.degrees(centre.pitch_rad))), np.max(np.abs(yaw - math.degrees(centre.yaw_rad)))))
    motion_deg = float(max(np.ptp(pitch), np.ptp(yaw)))
    result.figures.update({"largest offset from centre (deg)": f"{off_deg:.2f}",
                           "head motion in the still window (deg)": f"{motion_deg:.3f}"})
    result.verdict = _verdict(off_deg <= CENTRE_TOLERANCE_DEG and motion_deg <= STILL_DEG)
    return result


def check_location(samples: Sequence[HeadSample], robot: Optional[RobotPose], point_world_m: Sequence[float],
                   camera: CameraSpec, settle_end_s: float, end_s: float) -> ModeResult:
    """Location puts the world point on the camera's optical axis (forward kinematics of the head)."""
    window = _window(samples, settle_end_s, end_s)
    result = ModeResult("location", FAILED, {"point (m)": " ".join(f"{v:.2f}" for v in point_world_m),
                                             "samples": str(len(window))})
    if robot is None or len(window) < 3:
        result.notes.append("no robot pose" if robot is None else "too few joint states after settling")
        return result
    point_base = world_to_base(np.asarray(point_world_m, float), robot)
    misses = [math.degrees(axis_miss_angle_rad(HeadPose(p, y), camera, point_base)) for _, p, y in window]
    result.figures["largest axis miss after settling (deg)"] = f"{max(misses):.2f}"
    result.verdict = _verdict(max(misses) <= LOCATION_TOLERANCE_DEG)
    return result


def check_scanning(samples: Sequence[HeadSample], yaw_range_deg: Tuple[float, float],
                   pitch_range_deg: Tuple[float, float], start_s: float, end_s: float) -> ModeResult:
    """Scanning moves the head (a yaw sweep) and, once inside its configured ranges, stays there.

    The previous mode may leave the head outside the ranges; it must come inside within
    SCAN_ENTER_S of the request.
    """
    result, window, pitch_all, yaw_all = _head_degrees("scanning", samples, start_s, end_s, "while scanning")
    if pitch_all is None:
        return result
    m = SCAN_RANGE_MARGIN_DEG
    inside = ((yaw_all >= yaw_range_deg[0] - m) & (yaw_all <= yaw_range_deg[1] + m)
              & (pitch_all >= pitch_range_deg[0] - m) & (pitch_all <= pitch_range_deg[1] + m))
    result.figures["start pose (pitch, yaw deg)"] = f"{pitch_all[0]:.1f}, {yaw_all[0]:.1f}"
    if not inside.any():
        result.notes.append("the head never came inside the scanning ranges")
        return result
    first = int(np.argmax(inside))
    enter_s = window[first][0] - start_s
    pitch, yaw = pitch_all[first:], yaw_all[first:]
    sweep = float(np.ptp(yaw))
    outside = float(max(0.0, yaw_range_deg[0] - yaw.min(), yaw.max() - yaw_range_deg[1],
                        pitch_range_deg[0] - pitch.min(), pitch.max() - pitch_range_deg[1]))
    result.figures.update({"inside the ranges after (s)": f"{enter_s:.2f}",
                           "yaw swept inside (deg)": f"{sweep:.1f}",
                           "yaw seen (deg)": f"{yaw.min():.1f} .. {yaw.max():.1f}",
                           "pitch seen (deg)": f"{pitch.min():.1f} .. {pitch.max():.1f}",
                           "furthest outside the ranges (deg)": f"{outside:.2f}"})
    result.verdict = _verdict(enter_s <= SCAN_ENTER_S and sweep >= SCAN_MIN_SWEEP_DEG and outside <= m)
    return result


@dataclass(frozen=True)
class Stimulus:
    """A face or a voice the drivers published: when, and which way (+1 left, -1 right) it lies."""

    time_s: float
    kind: str
    side: int


def yaw_at(samples: Sequence[HeadSample], time_s: float) -> Optional[float]:
    """The head yaw (rad) of the last sample at or before ``time_s``."""
    best = None
    for t, _, yaw in samples:
        if t <= time_s:
            best = yaw
        else:
            break
    return best


def check_social(samples: Sequence[HeadSample], stimuli: Sequence[Stimulus]) -> ModeResult:
    """Social attends what the drivers publish: after each stimulus the head turns toward its side."""
    result = ModeResult("social", FAILED, {"stimuli": str(len(stimuli))})
    judged, correct = 0, 0
    for stimulus in stimuli:
        before = yaw_at(samples, stimulus.time_s)
        after = yaw_at(samples, stimulus.time_s + SOCIAL_RESPONSE_S)
        if before is None or after is None:
            continue
        judged += 1
        turn_deg = math.degrees(after - before) * stimulus.side
        if turn_deg >= SOCIAL_MIN_TURN_DEG:
            correct += 1
        else:
            result.notes.append(f"{stimulus.kind} at {stimulus.time_s:.2f} s on the {'left' if stimulus.side > 0 else 'right'}: "
                                f"turned {turn_deg:+.1f} deg toward it")
    result.figures.update({"stimuli judged": str(judged), "turned toward": str(correct)})
    if judged == 0:
        result.notes.append("no stimulus to judge (are the face and sound drivers running?)")
        return result
    result.verdict = _verdict(correct / judged >= SOCIAL_MIN_CORRECT_FRACTION)
    return result


#: (time_s, mutual_gaze, depth_m) of one face sighting on the wire.
Sighting = Tuple[float, bool, float]


def qualifying_seconds(sightings: Sequence[Sighting], radius_m: float) -> float:
    """The longest run of mutual-gaze sightings within ``radius_m`` (gaps below SEEK_GAP_S)."""
    longest, run_start, last = 0.0, None, None
    for t, mutual, depth in sorted(sightings):
        engaged = mutual and 0.0 < depth <= radius_m
        if not engaged:
            continue
        if last is None or t - last > SEEK_GAP_S:
            run_start = t
        last = t
        longest = max(longest, t - run_start)
    return longest


def check_seeking(final_value: Optional[int], final_time_s: Optional[float], sightings: Sequence[Sighting],
                  radius_m: float, confirmation_s: float, start_s: float) -> ModeResult:
    """Seeking reports 2 exactly when a qualifying face was published during the search, else 3."""
    during = [s for s in sightings if start_s <= s[0] <= (final_time_s if final_time_s is not None else math.inf)]
    held_s = qualifying_seconds(during, radius_m)
    engaged_any = any(m and 0.0 < d <= radius_m for _, m, d in during)
    result = ModeResult("seeking", FAILED, {"reported value": str(final_value),
                                            "longest qualifying face (s)": f"{held_s:.2f}",
                                            "needed (s)": f"{confirmation_s:.2f}"})
    if final_time_s is not None:
        result.figures["search time (s)"] = f"{final_time_s - start_s:.1f}"
    if final_value not in (2, 3):
        result.notes.append("seeking reported no result (2 or 3)")
        return result
    if held_s >= confirmation_s - SEEK_TIMING_SLACK_S:
        expected = 2
    elif not engaged_any:
        expected = 3
    else:
        result.notes.append("a face qualified only briefly: the expected result is undetermined")
        return result
    result.figures["expected value"] = str(expected)
    result.verdict = _verdict(final_value == expected)
    return result
