"""The reporter's watchdogs, against a node stand-in: a base left moving is stopped, a stall is made safe."""

from __future__ import annotations

import time
from types import SimpleNamespace

import conftest  # noqa: F401  (the generated message types on the path)
from overt_attention.runtime.loop import BASE_COMMAND_TIMEOUT_S, EXIT_LOOP_STALLED, STALL_EXIT_S, Reporter
from overt_attention.runtime.health import HealthMonitor


class FakeNode:
    def __init__(self, interface: str) -> None:
        self.config = SimpleNamespace(status_rate_hz=10.0, motion=SimpleNamespace(base_interface=interface))
        self.health = HealthMonitor("n", 50.0, {})
        self.base_moving_since_wall = None
        self.base_last_command_wall = 0.0
        self.stops = 0
        self.made_safe = 0
        self.exit_request = None

    def stop_base(self) -> None:
        self.stops += 1
        self.base_moving_since_wall = None

    def make_safe(self) -> None:
        self.made_safe += 1


def test_a_velocity_base_without_a_fresh_command_is_stopped_once():
    node = FakeNode("velocity")
    reporter = Reporter(node)
    now = time.monotonic()
    node.base_moving_since_wall = node.base_last_command_wall = now
    reporter._watch_base(now + BASE_COMMAND_TIMEOUT_S / 2)
    assert node.stops == 0
    reporter._watch_base(now + BASE_COMMAND_TIMEOUT_S + 0.01)
    reporter._watch_base(now + BASE_COMMAND_TIMEOUT_S + 0.1)
    assert node.stops == 1


def test_a_moveto_displacement_is_left_to_the_robot():
    node = FakeNode("moveto")
    reporter = Reporter(node)
    node.base_moving_since_wall = node.base_last_command_wall = time.monotonic()
    reporter._watch_base(time.monotonic() + 10.0)
    assert node.stops == 0


def ticked_once():
    """A node stand-in whose loop ticked once, 20 ms after start; (node, reporter, start)."""
    node = FakeNode("moveto")
    reporter = Reporter(node)
    start = reporter.started_wall
    node.health.tick_done(start + 0.02, 0.001)
    return node, reporter, start


def test_a_stalled_loop_is_made_safe_once_per_stall():
    node, reporter, start = ticked_once()
    reporter._watch_loop(start + 0.5)
    assert node.made_safe == 0
    reporter._watch_loop(start + 2.0)
    reporter._watch_loop(start + 2.5)
    assert node.made_safe == 1 and reporter.stalls == 1
    node.health.tick_done(start + 2.6, 0.001)
    reporter._watch_loop(start + 2.7)
    reporter._watch_loop(start + 5.0)
    assert node.made_safe == 2 and reporter.stalls == 2


def test_a_loop_stalled_for_good_asks_the_node_to_exit_for_respawn():
    node, reporter, start = ticked_once()
    reporter._watch_loop(start + 2.0)
    reporter._watch_loop(start + STALL_EXIT_S - 0.1)
    assert node.made_safe == 1 and node.exit_request is None
    reporter._watch_loop(start + STALL_EXIT_S + 0.1)
    assert node.exit_request is not None and node.exit_request[0] == EXIT_LOOP_STALLED
