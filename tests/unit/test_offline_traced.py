"""A traced run replays exactly: the core stepped at the node's irregular ticks, with its requests.

The "node" here is a supervised controller ticked at jittered times (seeded) in closed loop with the
simulated head and base; the trace is what the node publishes per tick. The replay gets only the
trace and the values of the inputs each tick held, and must decide exactly the same.
"""

import numpy as np
import pytest

from overt_attention.settings.config import DEFAULT_CONFIG_PATH, load_config
from overt_attention.control.controller import AttentionController
from overt_attention.runtime.offline import OfflineRunner
from overt_attention.runtime.supervisor import TickSupervisor
from overt_attention.sim.plants import BasePlant, HeadPlant, apply_action
from overt_attention.types import HeadPose, Percepts, RobotPose

CONFIG = load_config(DEFAULT_CONFIG_PATH)
#: set_mode requests at these times (s): a location, another location, disabled.
REQUESTS = [(0.3, "location", (3.0, -1.0, 1.2)), (2.1, "location", (2.0, 2.5, 0.4)), (4.0, "disabled", (0.0, 0.0, 0.0))]


def live_run(seed: int):
    """The node's ticks: 50 Hz with up to 15 ms of jitter, one joint state and pose per tick or two."""
    rng = np.random.default_rng(seed)
    supervisor = TickSupervisor(AttentionController(CONFIG))
    head, base = HeadPlant(initial=HeadPose(0.0, 0.0)), BasePlant(pose=RobotPose(0.0, 0.0, 0.0, 0.0))
    decisions, traced, values = [], [], {}
    arrivals = {}
    now_s, pending = 0.0, list(REQUESTS)
    while now_s < 5.0:
        now_s += 0.02 + rng.uniform(-0.005, 0.015)
        while pending and pending[0][0] <= now_s:
            _, state, location = pending.pop(0)
            assert supervisor.set_mode(state, location).success
        if rng.random() < 0.7:  # a new joint state and pose arrived since the last tick
            arrival_s = now_s - rng.uniform(0.0, 0.01)
            values = {"JointStates": head.step(arrival_s), "RobotPose": base.step(arrival_s)}
            arrivals = {role: (arrival_s, 0.0, 0) for role in values}
        trace = supervisor.traced(now_s, False, arrivals)
        decision = supervisor.step(Percepts(joints=values.get("JointStates"), pose=values.get("RobotPose")), now_s)
        apply_action(decision, head, base, now_s)
        traced.append((trace, dict(values)))
        decisions.append(decision)
    return decisions, traced


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_the_traced_replay_decides_exactly_as_the_live_run(seed):
    decisions, traced = live_run(seed)
    replayed = [tick.decision for tick in OfflineRunner(CONFIG).run_traced(traced)]
    assert len(replayed) == len(decisions)
    goals = [(i, d.head.final) for i, d in enumerate(decisions) if d.head is not None]
    assert len(goals) >= 2  # both locations were looked at
    assert replayed == decisions


def test_requests_are_applied_when_the_trace_counts_a_new_one():
    _, traced = live_run(0)
    requests = [tick.requests for tick, _ in traced]
    assert requests[0] == 0 and requests[-1] == len(REQUESTS)
    runner = OfflineRunner(CONFIG)
    modes = [tick.mode.value for tick in runner.run_traced(traced)]
    assert modes[0] == "disabled" and "location" in modes and modes[-1] == "disabled"
    first_location = next(i for i, tick in enumerate(traced) if tick[0].requests == 1)
    assert modes[first_location] == "location" and modes[first_location - 1] == "disabled"
