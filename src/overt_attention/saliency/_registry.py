"""Saliency models by name: the ``saliencyModel`` configuration key, and user plug-ins."""

from __future__ import annotations

import inspect
from typing import Callable, Dict, Tuple

from ._base import SaliencyModel

ModelFactory = Callable[..., SaliencyModel]

DEFAULT_MODEL = "colourSpectralResidual"
"""The model used when the configuration names none: spectral residual (the design's choice) on colour channels."""


class SaliencyRegistry:
    """Name -> factory; one instance (``REGISTRY``) holds the built-in models and any plug-ins."""

    def __init__(self) -> None:
        self._factories: Dict[str, ModelFactory] = {}

    def register(self, name: str, factory: ModelFactory, *, replace: bool = False) -> None:
        """Add a model under ``name`` (e.g. a network class); ``replace`` to override an existing one."""
        if not isinstance(name, str) or not name.isidentifier():
            raise ValueError(f"model `name` must be an identifier such as 'myNet'; got {name!r}")
        if not callable(factory):
            raise TypeError(f"`factory` must be callable (a SaliencyModel class); got {type(factory).__name__}")
        if name in self._factories and not replace:
            raise ValueError(f"saliency model {name!r} is already registered; pass replace=True to override it")
        self._factories[name] = factory

    def names(self) -> Tuple[str, ...]:
        """Registered names, in registration order."""
        return tuple(self._factories)

    def make(self, name: str, **params: object) -> SaliencyModel:
        """Build the model ``name`` with keyword ``params``; errors list what is valid."""
        factory = self._factories.get(name)
        if factory is None:
            raise ValueError(f"unknown saliency model {name!r}; expected one of: {', '.join(self._factories)}")
        try:
            signature = inspect.signature(factory)
        except (TypeError, ValueError):
            signature = None
        if signature is not None and not any(p.kind is p.VAR_KEYWORD for p in signature.parameters.values()):
            accepted = [p for p, v in signature.parameters.items() if v.kind in (v.KEYWORD_ONLY, v.POSITIONAL_OR_KEYWORD)]
            unknown = sorted(set(params) - set(accepted))
            if unknown:
                raise ValueError(
                    f"unknown parameter(s) {', '.join(unknown)} for saliency model {name!r}; "
                    f"accepted: {', '.join(accepted) or '(none)'}"
                )
        model = factory(**params)
        if not isinstance(model, SaliencyModel):
            raise TypeError(f"factory for {name!r} returned {type(model).__name__}, not a SaliencyModel")
        return model
