"""The node's explanation: events, the gaze target, verbose lines and the debug images, beside the loop.

:meth:`NodeExplainer.after_tick` runs in the control tick, under the node's lock, and does only
cheap things: the observer's bookkeeping (:class:`~overt_attention.explanation.explain.AttentionObserver`),
the events and the gaze target published, a throttled verbose line, and, only when a debug image
is wanted now, a render job (references to the frame and maps, the overlay's few numbers). The
drawing, the serialisation and the publishing of the images happen in :meth:`render_iteration`,
on a thread of its own, so a slow subscriber or a big image never delays a tick.
"""

from __future__ import annotations

import math
import threading
from dataclasses import dataclass
from typing import Dict, Mapping, Optional

import numpy as np
import rospy

from ..explanation.debug_images import CameraOverlay, render_attention, render_camera, render_saliency
from ..explanation.debug_windows import DebugWindows
from ..explanation.events import TargetChoice, TickRecord
from ..explanation.explain import (
    AttentionObserver, DebugMaps, decision_line, overlay_for_frame, target_point_world,
)
from ..perception.geometry import head_joint_in_base_m
from ..explanation.throttle import Throttle
from ..types import Action, ModeName, ModeStatus, Percepts
from .debug_topics import ATTENTION_IMAGE_TOPIC, CAMERA_IMAGE_TOPIC, DEBUG_IMAGE_RATE_HZ, SALIENCY_IMAGE_TOPIC
from .explain_publishers import ExplanationPublishers

#: Verbose decision lines: at most this many a second (the rest are counted and the count shown).
VERBOSE_LINES_HZ = 2.0
#: The inputs whose staleness is reported by an event (snapshot fields, by their topic role):
#: those that stream; faces and sound come only when there is something to report.
STALE_WATCHED = {"JointStates": "joints", "RobotPose": "pose", "Camera": "image"}
#: Their age limits when the node gives none (seconds).
STALE_AFTER_S = {"JointStates": 1.0, "RobotPose": 1.0, "Camera": 2.0}
_SNAPSHOT_STAMPS = ("joints", "faces", "sound", "pose", "image")


@dataclass(frozen=True)
class RenderJob:
    stamp_s: float
    now_s: float
    pixels: Optional[np.ndarray]
    overlay: Optional[CameraOverlay]
    maps: Optional[DebugMaps]


def input_ages_s(percepts: Percepts, now_s: float) -> Dict[str, Optional[float]]:
    """The age of each input of the snapshot at ``now_s`` (None: not there)."""
    ages: Dict[str, Optional[float]] = {}
    for name in _SNAPSHOT_STAMPS:
        value = getattr(percepts, name)
        ages[name] = None if value is None else max(0.0, now_s - value.stamp_s)
    return ages


class NodeExplainer:
    """Everything the node says about its choices; see the module docstring for the threads."""

    def __init__(self, config, controller, *, rate_hz: float = DEBUG_IMAGE_RATE_HZ,
                 stale_after_s: Optional[Mapping[str, float]] = None) -> None:
        self.config = config
        self.controller = controller
        limits = dict(STALE_AFTER_S, **(stale_after_s or {}))
        self.observer = AttentionObserver({field: limits[role] for role, field in STALE_WATCHED.items()})
        self.publishers = ExplanationPublishers(rate_hz)
        self.verbose = bool(config.verbose)
        self.windows = DebugWindows(self.verbose, lambda text: rospy.loginfo("%s: %s", rospy.get_name(), text))
        self._verbose_throttle = Throttle(VERBOSE_LINES_HZ)
        self._verbose_held = 0
        self._job_throttle = Throttle(rate_hz)
        self._job: Optional[RenderJob] = None
        self._job_ready = threading.Event()
        self._errors = 0
        self._error_throttle = Throttle(0.2)
        self._face_image_size = config.face_image_size

    # -- in the tick ------------------------------------------------------------------------
    def after_tick(self, now_s: float, percepts: Percepts, decision: Action,
                   ages_s: Optional[Mapping[str, Optional[float]]] = None) -> None:
        """Observe one tick and publish its events; call under the node's lock, after the step.

        Nothing it raises reaches the tick: an explanation that fails is logged (throttled) and
        the control goes on.
        """
        try:
            self._after_tick(now_s, percepts, decision, ages_s)
        except Exception as error:  # the explanation must never stop or disturb the control
            self._errors += 1
            if self._error_throttle.ready(now_s):
                rospy.logerr("%s: explanation failed (%d so far): %s: %s", rospy.get_name(), self._errors,
                             type(error).__name__, error)

    def _after_tick(self, now_s: float, percepts: Percepts, decision: Action,
                    ages_s: Optional[Mapping[str, Optional[float]]]) -> None:
        controller = self.controller
        mode = controller.active_mode.name
        choice = self._choice()
        ages = dict(ages_s) if ages_s is not None else input_ages_s(percepts, now_s)
        heading = percepts.pose.theta_rad if percepts.pose is not None else 0.0
        tick = TickRecord(now_s, mode, decision.status, decision, base_turning=self._base_turning(now_s),
                          input_ages_s=ages, choice=choice, heading_rad=heading)
        focus_before = self.observer.focus
        observation = self.observer.observe(tick, heading)
        self.publishers.publish_events(observation.events)
        if observation.focus is not None and observation.focus is not focus_before:
            self.publishers.publish_gaze_target(self._target_point(observation.focus, percepts), now_s)
        if self.verbose and (decision.head is not None or decision.base is not None or decision.reason):
            self._verbose_line(now_s, mode, decision, choice, ages)
        if self._images_wanted() and self._job_throttle.ready(now_s):
            self._job = self._make_job(now_s, percepts, mode, decision.status)
            self._job_ready.set()

    def _choice(self) -> Optional[TargetChoice]:
        return getattr(self.controller.active_mode, "target_choice", None)

    def _base_turning(self, now_s: float) -> bool:
        planner = self.controller.planner
        return bool(planner.base_active(now_s)) if hasattr(planner, "base_active") else False

    def _target_point(self, focus, percepts: Percepts):
        pose = percepts.pose
        x, y, theta = (pose.x_m, pose.y_m, pose.theta_rad) if pose is not None else (0.0, 0.0, 0.0)
        hx, hy, hz = head_joint_in_base_m()
        c, s = math.cos(theta), math.sin(theta)
        return target_point_world(focus, (x + c * hx - s * hy, y + s * hx + c * hy, hz))

    def _verbose_line(self, now_s: float, mode: ModeName, decision: Action, choice, ages) -> None:
        if not self._verbose_throttle.ready(now_s):
            self._verbose_held += 1
            return
        held, self._verbose_held = self._verbose_held, 0
        line = decision_line(now_s, mode, decision, choice, ages)
        rospy.loginfo("%s: %s%s", rospy.get_name(), line, f" [{held} more decisions since]" if held else "")

    def camera_wanted(self) -> bool:
        """Someone watches the camera view (its topic, or a debug window): the node needs the camera's
        images for it even in a mode that reads none."""
        return self.windows.active or self.publishers.images[CAMERA_IMAGE_TOPIC].get_num_connections() > 0

    def _images_wanted(self) -> bool:
        return self.windows.active or any(p.get_num_connections() > 0 for p in self.publishers.images.values())

    def _make_job(self, now_s: float, percepts: Percepts, mode: ModeName, status: ModeStatus) -> RenderJob:
        frame = percepts.image
        overlay = None
        if frame is not None:
            overlay = overlay_for_frame(self.observer, frame, self.controller.resolver, percepts, mode=mode,
                                        status=status, face_image_size=self._face_image_size)
        maps = getattr(self.controller.active_mode, "debug_maps", None)
        return RenderJob(frame.stamp_s if frame is not None else now_s, now_s,
                         frame.pixels if frame is not None else None, overlay, maps)

    # -- on the render thread -----------------------------------------------------------------
    def render_iteration(self, timeout_s: float = 0.5) -> None:
        """Wait for a render job, then draw and publish the images that are wanted."""
        if not self._job_ready.wait(timeout_s):
            return
        self._job_ready.clear()
        job = self._job
        if job is None:
            return
        renderers = {}
        if job.pixels is not None and job.overlay is not None:
            renderers[CAMERA_IMAGE_TOPIC] = lambda: render_camera(job.pixels, job.overlay)
        maps = job.maps
        if maps is not None and maps.saliency is not None:
            renderers[SALIENCY_IMAGE_TOPIC] = lambda: render_saliency(maps.saliency, winner_px=maps.winner_px)
        if maps is not None and maps.attention is not None:
            renderers[ATTENTION_IMAGE_TOPIC] = lambda: render_attention(
                maps.attention, habituation=maps.habituation, inhibited=maps.inhibited, winner_px=maps.winner_px)
        rendered = self.publishers.render_due(job.now_s, renderers, job.stamp_s, windows=self.windows.active)
        self.windows.show(rendered)

    def close(self, now_s: float) -> None:
        """Publish the events that end what is still open (a shift, a base turn); say what was published."""
        self.publishers.publish_events(self.observer.close(now_s, self.controller.active_mode.name))
        counts = ", ".join(f"{topic} {count}" for topic, count in self.publishers.published.items())
        rospy.loginfo("%s: debug images published: %s; %d events", rospy.get_name(), counts,
                      self.publishers.events_published)
