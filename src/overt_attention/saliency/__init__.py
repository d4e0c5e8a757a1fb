"""Bottom-up visual saliency for the scanning mode: where in the camera image is worth a look.

One interface, :class:`SaliencyModel`: ``model.compute(image, *, stamp_s=None, head_moving=False)``
takes an ``(H, W, 3)`` RGB or ``(H, W)`` grey image (uint8, uint16 or float in [0, 1]; never
modified) and returns a float32 map of shape ``(h, w)`` in [0, 1] at the working size:
``w = map_width_px`` (default 64) and ``h = round(H * w / W)``, the camera's aspect ratio.

Models by name (the ``saliencyModel`` configuration key), via :func:`make_saliency_model`:

* ``spectralResidual``: Hou & Zhang 2007.
* ``colourSpectralResidual`` (default): the same on a luminance and two colour-opponent channels.
* ``fineGrained``: OpenCV contrib's fine-grained model (the original node's choice).
* ``ittiKoch``: Itti, Koch & Niebur 1998.
* ``aim``: Bruce & Tsotsos' information maximisation, with a basis learned offline.
* ``onnx``: a user-supplied network file run by ``cv2.dnn`` (``model_path=...``).

``motion`` (frame differencing, silent while the head moves) combines with any of them through
:class:`CombinedSaliency`. A new model subclasses :class:`SaliencyModel` (implementing
``_saliency``) and is added with :func:`register_saliency_model`. No ROS, numpy and OpenCV only.
"""

from __future__ import annotations

from pathlib import Path
from typing import Optional, Tuple, Union

from ._aim import Aim, load_aim_basis
from ._base import DEFAULT_MAP_WIDTH_PX, SaliencyModel, check_image
from ._colour_spectral import ColourSpectralResidual
from ._data import data_path as _data_path_impl
from ._fine_grained import FineGrained
from ._itti import IttiKoch, normalise_n
from ._motion import CombinedSaliency, MotionSaliency
from ._onnx import OnnxSaliency
from ._registry import DEFAULT_MODEL, ModelFactory, SaliencyRegistry
from ._spectral import OPENCV_COMPATIBLE, SpectralResidual, spectral_residual

REGISTRY = SaliencyRegistry()
"""The registry :func:`make_saliency_model` reads; built-in models first, plug-ins after."""

for _cls in (SpectralResidual, ColourSpectralResidual, FineGrained, IttiKoch, Aim, OnnxSaliency, MotionSaliency):
    REGISTRY.register(_cls.name, _cls)
del _cls


def make_saliency_model(name: str = DEFAULT_MODEL, **params: object) -> SaliencyModel:
    """Build a saliency model by name, e.g. ``make_saliency_model("ittiKoch", width_px=256)``.

    Raises:
        ValueError: for an unknown name (listing the valid ones) or an unknown parameter (listing
            the accepted ones).
    """
    return REGISTRY.make(name, **params)


def register_saliency_model(name: str, factory: ModelFactory, *, replace: bool = False) -> None:
    """Make a user's model available to :func:`make_saliency_model` under ``name``."""
    REGISTRY.register(name, factory, replace=replace)


def available_models() -> Tuple[str, ...]:
    """Names :func:`make_saliency_model` accepts."""
    return REGISTRY.names()


def _data_path(filename: Optional[str] = None, *, data_dir: Union[str, Path, None] = None) -> Path:
    """The project's data folder (``<repo>/data`` next to ``src/``), or a file in it; ``data_dir`` overrides."""
    return _data_path_impl(filename, data_dir=data_dir)


__all__ = [
    "Aim",
    "ColourSpectralResidual",
    "CombinedSaliency",
    "DEFAULT_MAP_WIDTH_PX",
    "DEFAULT_MODEL",
    "FineGrained",
    "IttiKoch",
    "MotionSaliency",
    "OPENCV_COMPATIBLE",
    "OnnxSaliency",
    "REGISTRY",
    "SaliencyModel",
    "SpectralResidual",
    "available_models",
    "check_image",
    "load_aim_basis",
    "make_saliency_model",
    "normalise_n",
    "register_saliency_model",
    "spectral_residual",
]
