"""The status integers of the wire (the ROS status topic, the NAOqi service), in one place for both shells."""

from __future__ import annotations

from typing import Dict

from ..types import ModeStatus

STATUS_WIRE_VALUES: Dict[ModeStatus, int] = {
    ModeStatus.IDLE: 0,
    ModeStatus.DEFAULT: -1,
    ModeStatus.WORKING: 1,
    ModeStatus.SUCCESS: 2,
    ModeStatus.FAILURE: 3,
}
STATUS_FROM_WIRE: Dict[int, ModeStatus] = {value: status for status, value in STATUS_WIRE_VALUES.items()}
