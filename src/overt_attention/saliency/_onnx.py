"""A user-supplied network (ONNX file) as a saliency model, run by OpenCV's DNN module."""

from __future__ import annotations

from pathlib import Path
from typing import Optional, Sequence, Tuple, Union

import cv2
import numpy as np

from ._base import DEFAULT_MAP_WIDTH_PX, SaliencyModel, check_positive_int, to_float


class OnnxSaliency(SaliencyModel):
    """Runs an ONNX network with ``cv2.dnn`` and takes its output as a saliency map.

    The network takes one float tensor of shape (1, C, H, W), C = 3 (RGB, or BGR with
    ``swap_rb``) or 1 (grey), and returns a tensor whose last two axes are the map (any leading
    axes of size 1, e.g. (1, 1, h, w)). The input is (image in [0, 1] - mean) / std per channel.
    No file is fetched: ``model_path`` is a file the user provides.

    Parameters:
        model_path: the ``.onnx`` file.
        input_size_px: (width, height) the network expects.
        mean: per-channel mean subtracted from the [0, 1] image (ImageNet's by default).
        std: per-channel standard deviation divided out.
        channels: 3 for colour input, 1 for grey.
        swap_rb: feed BGR instead of RGB (networks trained with OpenCV's channel order).
        map_width_px: output width (see the package docstring).
    """

    name = "onnx"

    def __init__(
        self,
        *,
        model_path: Union[str, Path],
        input_size_px: Tuple[int, int] = (224, 224),
        mean: Sequence[float] = (0.485, 0.456, 0.406),
        std: Sequence[float] = (0.229, 0.224, 0.225),
        channels: int = 3,
        swap_rb: bool = False,
        map_width_px: int = DEFAULT_MAP_WIDTH_PX,
    ) -> None:
        super().__init__(map_width_px=map_width_px)
        path = Path(model_path)
        if not path.is_file():
            raise FileNotFoundError(f"`model_path` must be an existing .onnx file; got {str(path)!r}")
        if channels not in (1, 3):
            raise ValueError(f"`channels` must be 1 (grey) or 3 (colour); got {channels!r}")
        if len(input_size_px) != 2:
            raise ValueError(f"`input_size_px` must be (width, height); got {input_size_px!r}")
        self.input_size_px = (
            check_positive_int(input_size_px[0], name="input_size_px[0]"),
            check_positive_int(input_size_px[1], name="input_size_px[1]"),
        )
        self.channels = int(channels)
        self.mean = np.asarray(mean, np.float32).reshape(-1)[: self.channels]
        self.std = np.asarray(std, np.float32).reshape(-1)[: self.channels]
        if self.mean.size != self.channels or self.std.size != self.channels or np.any(self.std <= 0):
            raise ValueError(
                f"`mean` and `std` need {self.channels} values, std > 0; got mean={mean!r}, std={std!r}"
            )
        self.swap_rb = bool(swap_rb)
        self.model_path = path
        try:
            self._net = cv2.dnn.readNetFromONNX(str(path))
        except cv2.error as exc:
            raise ValueError(f"`model_path` {str(path)!r} is not an ONNX model OpenCV can read: {exc}") from exc

    def _blob(self, image: np.ndarray) -> np.ndarray:
        img = to_float(image)
        if self.channels == 3 and img.ndim == 2:
            img = np.repeat(img[:, :, None], 3, axis=2)
        elif self.channels == 1 and img.ndim == 3:
            img = cv2.cvtColor(img, cv2.COLOR_RGB2GRAY)
        img = cv2.resize(img, self.input_size_px, interpolation=cv2.INTER_AREA)
        if img.ndim == 2:
            img = img[:, :, None]
        if self.swap_rb and self.channels == 3:
            img = img[:, :, ::-1]
        img = (img - self.mean) / self.std
        return np.ascontiguousarray(img.transpose(2, 0, 1)[None], dtype=np.float32)

    def _saliency(self, image: np.ndarray, *, stamp_s: Optional[float], head_moving: bool) -> np.ndarray:
        self._net.setInput(self._blob(image))
        out = np.asarray(self._net.forward(), np.float32)
        squeezed = out.reshape(out.shape[-2:]) if out.ndim >= 2 and int(np.prod(out.shape[:-2])) == 1 else None
        if squeezed is None:
            raise ValueError(
                f"network {str(self.model_path)!r} returned shape {out.shape}; expected (..., h, w) with "
                "leading axes of size 1"
            )
        return squeezed
