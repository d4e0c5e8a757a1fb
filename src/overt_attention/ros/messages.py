"""Make the generated message classes importable, then import them.

In a catkin workspace (``source devel/setup.bash``) the types are catkin's and import as they are.
Otherwise ``make setup`` generates ``overt_attention.msg``/``.srv`` and ``control_msgs`` into the
build folder (see :mod:`overt_attention.ros.msggen`). A shell that sourced ``build/setup.bash`` has
that folder on ``PYTHONPATH``; the venv's ``overt-attention`` entry point needs nothing sourced,
because this module adds the folder itself.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

import overt_attention

REPO_DIR = Path(__file__).resolve().parents[3]
BUILD_DIR = Path(os.environ.get("OVERT_ATTENTION_BUILD", REPO_DIR / "build"))
GENERATED_PYTHON_DIR = BUILD_DIR / "python"


def ensure_generated_on_path() -> None:
    """Put the generated messages on ``sys.path`` and merge them into the ``overt_attention`` package."""
    folder = str(GENERATED_PYTHON_DIR)
    if not (GENERATED_PYTHON_DIR / "overt_attention" / "msg" / "__init__.py").is_file():
        raise ImportError(
            f"generated message classes not found in {GENERATED_PYTHON_DIR}; run `make setup` first"
        )
    if folder not in sys.path:
        sys.path.insert(0, folder)
    portion = str(GENERATED_PYTHON_DIR / "overt_attention")
    if portion not in overt_attention.__path__:
        overt_attention.__path__.append(portion)


def _types_importable() -> bool:
    """True when the message types already import (a catkin devel or install space)."""
    try:
        import control_msgs.msg  # noqa: F401
        import overt_attention.msg  # noqa: F401
        import overt_attention.srv  # noqa: F401
    except ImportError:
        return False
    return True


if not _types_importable():
    ensure_generated_on_path()

from control_msgs.msg import (  # noqa: E402
    FollowJointTrajectoryAction,
    FollowJointTrajectoryFeedback,
    FollowJointTrajectoryGoal,
    FollowJointTrajectoryResult,
)
from overt_attention.msg import AttentionEvent, Status, TickTrace, face_detection_msg_file  # noqa: E402
from overt_attention.srv import setMode, setModeRequest, setModeResponse  # noqa: E402

__all__ = [
    "AttentionEvent",
    "FollowJointTrajectoryAction",
    "FollowJointTrajectoryFeedback",
    "FollowJointTrajectoryGoal",
    "FollowJointTrajectoryResult",
    "Status",
    "TickTrace",
    "face_detection_msg_file",
    "setMode",
    "setModeRequest",
    "setModeResponse",
]
