"""``overtAttentionTestConfiguration.ini``: which modes to test, on which platform, how verbosely."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Dict, List, Tuple, Union

#: The modes the harness tests, in the design's order (the file's line order decides the run order).
MODE_KEYS = ("disabled", "location", "social", "scanning", "seeking")
PLATFORMS = ("robot", "simulator")
_BOOLEANS = {"true": True, "false": False}


class TestConfigurationError(ValueError):
    """A test configuration file that cannot be used; the message names the line."""

    __test__ = False  # not a pytest class


@dataclass(frozen=True)
class TestConfiguration:
    """The parsed file: ``modes`` in file order with whether each is tested."""

    __test__ = False  # not a pytest class

    modes: Tuple[Tuple[str, bool], ...]
    platform: str
    verbose: bool

    def selected(self) -> List[str]:
        return [name for name, on in self.modes if on]


def parse_test_configuration(text: str, source: str = "<text>") -> TestConfiguration:
    """Key-value lines (``#`` comments); every mode key, ``platform`` and ``verboseMode`` once."""
    values: Dict[str, str] = {}
    order: List[str] = []
    for number, raw in enumerate(text.splitlines(), 1):
        line = raw.split("#", 1)[0].strip()
        if not line:
            continue
        parts = line.split()
        if len(parts) != 2:
            raise TestConfigurationError(f"{source}:{number}: expected 'key value', got {raw.strip()!r}")
        key, value = parts
        if key not in MODE_KEYS + ("platform", "verboseMode"):
            raise TestConfigurationError(f"{source}:{number}: unknown key {key!r}")
        if key in values:
            raise TestConfigurationError(f"{source}:{number}: key {key!r} given twice")
        values[key] = value
        order.append(key)
    missing = [k for k in MODE_KEYS + ("platform", "verboseMode") if k not in values]
    if missing:
        raise TestConfigurationError(f"{source}: missing key(s): {', '.join(missing)}")
    for key in MODE_KEYS + ("verboseMode",):
        if values[key].lower() not in _BOOLEANS:
            raise TestConfigurationError(f"{source}: {key} must be true or false, got {values[key]!r}")
    if values["platform"] not in PLATFORMS:
        raise TestConfigurationError(f"{source}: platform must be one of {', '.join(PLATFORMS)}, got {values['platform']!r}")
    modes = tuple((k, _BOOLEANS[values[k].lower()]) for k in order if k in MODE_KEYS)
    return TestConfiguration(modes, values["platform"], _BOOLEANS[values["verboseMode"].lower()])


def load_test_configuration(path: Union[str, Path]) -> TestConfiguration:
    return parse_test_configuration(Path(path).read_text(), str(path))
