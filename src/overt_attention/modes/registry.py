"""The mode table: which class serves each mode. The controller validates it at start-up."""

from __future__ import annotations

from typing import Dict, Type

from ..types import ModeName
from .base import Mode
from .disabled import DisabledMode
from .location import LocationMode
from .scanning import ScanningMode
from .seeking import SeekingMode
from .social import SocialMode

#: The modes this version provides (one line per mode).
MODE_TABLE: Dict[ModeName, Type[Mode]] = {
    ModeName.DISABLED: DisabledMode,
    ModeName.LOCATION: LocationMode,
    ModeName.SOCIAL: SocialMode,
    ModeName.SEEKING: SeekingMode,
    ModeName.SCANNING: ScanningMode,
}
