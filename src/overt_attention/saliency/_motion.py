"""Motion saliency by frame differencing, and its combination with a static model."""

from __future__ import annotations

from typing import Optional

import cv2
import numpy as np

from ._base import (
    DEFAULT_MAP_WIDTH_PX,
    SaliencyModel,
    check_non_negative,
    check_positive_int,
    resize_map,
    resize_to_width,
    shared_resizes,
    to_grey,
)


class MotionSaliency(SaliencyModel):
    """Absolute difference of consecutive frames: a moving person or object draws a scanning robot.

    A moving camera makes the whole image change, so the channel is silent while
    ``head_moving=True``, forgets the previous frame, and needs one still frame after the head stops
    (plus ``settle_s`` if stamps are given) before it reports again. It also restarts when the stamps
    go backwards (simulation restart, bag loop) or jump by more than ``max_gap_s``.

    The map is on an absolute scale, not stretched per frame: a change of ``full_scale`` (grey
    levels on 0..1) or more gives 1, changes below ``noise_floor`` give 0, so a still scene gives an
    all-zero map instead of amplified sensor noise.

    Parameters:
        width_px: working width (grey, blurred by ``blur_sigma_px``) the frames are compared at.
        blur_sigma_px: Gaussian pre-smoothing in working pixels, against noise and small shakes.
        noise_floor: differences at or below this are 0 (0..1 grey scale).
        full_scale: difference mapped to 1.
        settle_s: quiet time after the head stops, seconds (needs ``stamp_s``).
        max_gap_s: a longer gap between frames restarts the channel, seconds.
        map_width_px: output width (see the package docstring).
    """

    name = "motion"

    def __init__(
        self,
        *,
        width_px: int = 64,
        blur_sigma_px: float = 1.0,
        noise_floor: float = 0.04,
        full_scale: float = 0.25,
        settle_s: float = 0.0,
        max_gap_s: float = 1.0,
        map_width_px: int = DEFAULT_MAP_WIDTH_PX,
    ) -> None:
        super().__init__(map_width_px=map_width_px)
        self.width_px = check_positive_int(width_px, name="width_px", minimum=8)
        self.blur_sigma_px = check_non_negative(blur_sigma_px, name="blur_sigma_px")
        self.noise_floor = check_non_negative(noise_floor, name="noise_floor")
        self.full_scale = check_non_negative(full_scale, name="full_scale")
        if self.full_scale <= self.noise_floor:
            raise ValueError(f"`full_scale` must exceed `noise_floor` ({noise_floor}); got {full_scale!r}")
        self.settle_s = check_non_negative(settle_s, name="settle_s")
        self.max_gap_s = check_non_negative(max_gap_s, name="max_gap_s")
        self._previous: Optional[np.ndarray] = None
        self._previous_stamp_s: Optional[float] = None
        self._still_since_s: Optional[float] = None

    def reset(self) -> None:
        """Forget the previous frame; the next frame only primes the channel."""
        self._previous = None
        self._previous_stamp_s = None
        self._still_since_s = None

    def _prepare(self, image: np.ndarray) -> np.ndarray:
        grey = to_grey(resize_to_width(image, self.width_px))
        if self.blur_sigma_px > 0:
            k = 2 * int(np.ceil(2.0 * self.blur_sigma_px)) + 1
            grey = cv2.GaussianBlur(grey, (k, k), self.blur_sigma_px)
        return grey

    def _saliency(self, image: np.ndarray, *, stamp_s: Optional[float], head_moving: bool) -> np.ndarray:
        work_shape = self.map_shape(image.shape)
        if head_moving:
            self.reset()
            return np.zeros(work_shape, np.float32)
        if stamp_s is not None and self._previous_stamp_s is not None:
            gap = stamp_s - self._previous_stamp_s
            if gap < 0 or gap > self.max_gap_s:
                self.reset()
        frame = self._prepare(image)
        previous = self._previous
        if previous is not None and previous.shape != frame.shape:
            previous = None  # the image size changed: nothing comparable
        if stamp_s is not None and self._still_since_s is None:
            self._still_since_s = stamp_s
        self._previous = frame
        self._previous_stamp_s = stamp_s
        if previous is None:
            return np.zeros(work_shape, np.float32)
        if stamp_s is not None and self._still_since_s is not None and stamp_s - self._still_since_s < self.settle_s:
            return np.zeros(work_shape, np.float32)
        diff = np.abs(frame - previous)
        return (diff - self.noise_floor) * np.float32(1.0 / (self.full_scale - self.noise_floor))

    def _finish(self, saliency: np.ndarray) -> np.ndarray:
        return np.clip(saliency, 0.0, 1.0).astype(np.float32)  # absolute scale: no min-max


class CombinedSaliency(SaliencyModel):
    """A static model plus a motion channel: S = (static + w * motion) / (1 + w), in [0, 1].

    With ``motion_weight`` w = 1 a clearly moving region (motion 1) scores at least 0.5 and beats
    every still region whose static saliency is below its own; ``head_moving`` is passed to both.

    Parameters:
        static: any :class:`SaliencyModel`; its ``map_width_px`` sets the output size.
        motion: a :class:`MotionSaliency` (or another model); resized to the static map.
        motion_weight: w >= 0.
    """

    def __init__(self, static: SaliencyModel, motion: SaliencyModel, *, motion_weight: float = 1.0) -> None:
        for label, m in (("static", static), ("motion", motion)):
            if not isinstance(m, SaliencyModel):
                raise TypeError(f"`{label}` must be a SaliencyModel; got {type(m).__name__}")
        super().__init__(map_width_px=static.map_width_px)
        self.static = static
        self.motion = motion
        self.motion_weight = check_non_negative(motion_weight, name="motion_weight")
        self.name = f"{static.name}+{motion.name}"

    def reset(self) -> None:
        """Reset both channels."""
        self.static.reset()
        self.motion.reset()

    def _saliency(self, image: np.ndarray, *, stamp_s: Optional[float], head_moving: bool) -> np.ndarray:
        with shared_resizes():  # both channels shrink the same camera image: once
            s = self.static.compute(image, stamp_s=stamp_s, head_moving=head_moving)
            m = resize_map(self.motion.compute(image, stamp_s=stamp_s, head_moving=head_moving), s.shape)
        return (s + self.motion_weight * m) / (1.0 + self.motion_weight)

    def _finish(self, saliency: np.ndarray) -> np.ndarray:
        return np.clip(saliency, 0.0, 1.0).astype(np.float32)  # both parts already in [0, 1]
