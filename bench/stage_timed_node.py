#!/usr/bin/env python3
"""The overtAttention node with each stage of its control loop timed by the thread's CPU clock.

    STAGE_TIMES_OUT=FILE .venv/bin/python bench/stage_timed_node.py [ROS arguments]

``bench/profile_node.py --stages`` runs it in place of ``overt-attention node``. Each timed call
(the loop's tick, split into timer and woken ticks; the controller's step, its resolve and move
stages; acting, the explanation, the snapshot and the status; the input callbacks) adds its
``time.thread_time()`` to a counter, keyed also by the kind of tick it ran in; the counters go
to ``FILE`` as JSON about every two seconds, with the (system-wide) monotonic time they were written. Thread CPU, not wall time: a stage waiting for the
GIL is not charged for it.
"""

from __future__ import annotations

import collections
import json
import os
import sys
import threading
import time

from overt_attention.cli import single_threaded_numerics

single_threaded_numerics()

from overt_attention.control import controller  # noqa: E402
from overt_attention.perception import resolve  # noqa: E402
from overt_attention.ros import node  # noqa: E402
from overt_attention.runtime import inputs, loop  # noqa: E402

OUT = os.environ["STAGE_TIMES_OUT"]
WRITE_PERIOD_S = 2.0
_totals = collections.defaultdict(lambda: [0, 0.0])  # key -> [calls, thread CPU seconds]
_tick_kind = threading.local()
_last_write = [time.monotonic()]


def _timed(cls, name: str, label: str) -> None:
    original = getattr(cls, name)

    def wrapper(self, *args, **kwargs):
        is_tick = name == "tick"
        if is_tick:
            _tick_kind.value = "woken" if args[0] else "timer"
        started = time.thread_time()
        try:
            return original(self, *args, **kwargs)
        finally:
            kind = getattr(_tick_kind, "value", "") if threading.current_thread().name == "control-loop" else ""
            entry = _totals[f"{label} ({kind})" if kind else label]
            entry[0] += 1
            entry[1] += time.thread_time() - started
            if is_tick:
                _tick_kind.value = ""
                if time.monotonic() - _last_write[0] > WRITE_PERIOD_S:
                    _last_write[0] = time.monotonic()
                    with open(OUT + ".tmp", "w") as out:
                        json.dump({"clock_s": time.monotonic(), "stages": dict(_totals)}, out)
                    os.replace(OUT + ".tmp", OUT)

    setattr(cls, name, wrapper)


for cls, name, label in (
    (loop.ControlLoop, "tick", "tick"),
    (loop.TickSupervisor, "step", "step"),
    (resolve.Resolver, "resolve", "resolve"),
    (controller.AttentionController, "_move", "move"),
    (node.OvertAttentionNode, "act", "act"),
    (node.OvertAttentionNode, "after_step", "explanation"),
    (node.OvertAttentionNode, "publish_status", "status"),
    (inputs.InputStore, "traced_snapshot", "snapshot"),
    (node.OvertAttentionNode, "_on_image", "image callback"),
    (node.OvertAttentionNode, "_on_joint_state", "joint state callback"),
    (node.OvertAttentionNode, "_on_faces", "face callback"),
):
    _timed(cls, name, label)

if __name__ == "__main__":
    sys.argv = ["overt-attention"] + sys.argv[1:]
    raise SystemExit(node.main(None))
