"""The NAOqi shell: the same core on a Pepper running NAOqi, over LibQi, without ROS.

``qi`` (LibQi's Python bindings, PyPI) is optional: nothing in this package imports it at import
time except through :func:`require_qi`, which says how to install it when it is missing.
"""

from __future__ import annotations

QI_REQUIREMENT = "qi>=3.1.5,<3.2"


class QiMissingError(ImportError):
    """LibQi's Python bindings are not installed."""


def require_qi():
    """Import and return the ``qi`` module, or raise :class:`QiMissingError` saying how to get it."""
    try:
        import qi  # type: ignore[import-not-found]
    except ImportError as error:
        raise QiMissingError(
            "the NAOqi back end needs LibQi's Python bindings, which are not installed: "
            f"pip install 'overt-attention[naoqi]' (or pip install '{QI_REQUIREMENT}'); "
            "PyPI has wheels for CPython on Linux x86_64. "
            f"(import error: {error})"
        ) from error
    return qi
