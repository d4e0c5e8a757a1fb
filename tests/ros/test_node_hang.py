"""A tick that really hangs in the running node, and the base watchdog of the velocity interface.

The node is the real one, started by ``hanging_node.py`` with one fault injected: while a flag file
exists, location mode's step blocks (holding the tick lock). The node runs with the velocity
interface, turning its base towards a location behind it, when the test makes the tick hang.
Asserted: the base gets a stop from the base watchdog 0.5 s after its last command (before the
loop counts as stalled); ``/diagnostics`` then reports the loop STALLED at level ERROR, never
"running", while the status keeps coming at its rate and the service keeps answering (refusing,
with the reason, within its wait); the head goal is cancelled; when the hang ends the loop is
reported running again and serves a new request. A second hang that never ends makes the node
exit with code 4 after ``STALL_EXIT_S``, for roslaunch's respawn.
"""

from __future__ import annotations

import math
import re
import tempfile
import time
from pathlib import Path

import pytest

from overt_attention.ros.loop import BASE_COMMAND_TIMEOUT_S, EXIT_LOOP_STALLED, STALL_EXIT_S

from conftest import REPO, VENV_BIN, Process, TopicWatcher, wait_until
from test_node_faults import TOPICS, Inputs, faulty_server, goal_lines, set_mode_proxy

pytestmark = pytest.mark.ros

LAUNCHER = str(REPO / "tests" / "ros" / "hanging_node.py")
HANG_S = 4.0


def loop_entry(msg):
    return next(s for s in msg.status if s.name.endswith("control loop"))


def moving(twist) -> bool:
    return abs(twist.angular.z) > 1e-9


def cancels(server: Process):
    return [float(t) for t in re.findall(r"^cancel (\S+)$", server.log(), re.M)]


def test_a_hanging_tick_is_reported_stalled_made_safe_survived_and_given_up_when_it_lasts(ros_client):
    from diagnostic_msgs.msg import DiagnosticArray
    from geometry_msgs.msg import Twist

    from overt_attention.ros.messages import Status

    flag = Path(tempfile.mkdtemp(prefix="overt-attention-hang-")) / "hang"
    server = faulty_server("server-hang-tick", "--hang")
    node = Process("node-hang", [str(VENV_BIN / "python"), LAUNCHER, str(flag), "_baseInterface:=velocity"])
    wheels = TopicWatcher(ros_client, TOPICS.wheels, Twist)
    diagnostics = TopicWatcher(ros_client, "/diagnostics", DiagnosticArray)
    status = TopicWatcher(ros_client, "/overtAttention/mode", Status)
    inputs = Inputs(ros_client)
    try:
        set_mode = set_mode_proxy(ros_client)
        wait_until(lambda: "server up" in server.log(), 20, "the server did not start")
        assert set_mode("location", -3.0, 0.5, 1.2).mode_set_success == 1  # behind: the base turns
        wait_until(lambda: any(moving(t) for t in wheels.since(0)), 20, "the base never turned\n" + node.log())
        flag.touch()
        wait_until(lambda: "hang " in node.log(), 5, "the tick did not hang")
        hang_start = time.monotonic()
        the_base_watchdog_stops_the_base(wheels, node)
        stalled_is_reported_while_status_and_service_go_on(diagnostics, status, set_mode, node, server, hang_start)
        flag.unlink()
        the_loop_runs_again(diagnostics, set_mode, node, server)
        flag.touch()  # a hang that never ends
        given_up = time.monotonic()
        node.popen.wait(STALL_EXIT_S + 15)
        print(f"hang: the node exited {time.monotonic() - given_up:.1f} s into a hang without end, code "
              f"{node.popen.returncode}")
    finally:
        flag.unlink(missing_ok=True)
        inputs.close()
        for watcher in (wheels, diagnostics, status):
            watcher.close()
        code = node.stop()
        server.stop()
    assert code == EXIT_LOOP_STALLED, node.log()[-3000:]
    assert f"exiting with code {EXIT_LOOP_STALLED}" in node.log()


def the_base_watchdog_stops_the_base(wheels, node) -> None:
    wait_until(lambda: "no base command for" in node.log(), 3, "the base watchdog did not act\n" + node.log())
    time.sleep(0.3)
    stamped = [(t, m) for t, m in wheels.messages]
    last_moving = max(t for t, m in stamped if moving(m))
    stops = [t for t, m in stamped if t > last_moving and not moving(m)]
    assert stops, "no stop after the last velocity command"
    gap = stops[0] - last_moving
    print(f"\nhang: base stopped {gap:.3f} s after its last velocity command (timeout {BASE_COMMAND_TIMEOUT_S} s)")
    assert BASE_COMMAND_TIMEOUT_S - 0.05 <= gap <= BASE_COMMAND_TIMEOUT_S + 0.45, gap
    log = node.log()
    assert "STALLED" not in log or log.index("no base command for") < log.index("STALLED"), "stopped by the stall"


def stalled_is_reported_while_status_and_service_go_on(diagnostics, status, set_mode, node, server,
                                                      hang_start) -> None:
    wait_until(lambda: "STALLED" in node.log(), 3, "the stall was not noticed\n" + node.log())
    answered = []
    for _ in range(3):
        before = time.monotonic()
        answered.append((set_mode("social", 0, 0, 0).mode_set_success, time.monotonic() - before))
    time.sleep(max(0.0, hang_start + HANG_S - time.monotonic()))
    window = diagnostics.since(hang_start + 1.5)
    loops = [loop_entry(m) for m in window]
    print(f"hang: {len(loops)} diagnostics during the hang: {sorted({(e.level, e.message[:24]) for e in loops})}; "
          f"status messages {len(status.since(hang_start + 1.0))} in {HANG_S - 1.0:.1f} s; service {answered}")
    assert len(loops) >= 2 and all(e.level == 2 and "STALLED" in e.message for e in loops), loops
    assert len(status.since(hang_start + 1.0)) >= 0.6 * 10 * (HANG_S - 1.0)
    assert all(success == 0 and seconds < 1.0 for success, seconds in answered), answered
    assert "the control loop is stalled" in node.log()
    assert any(t >= hang_start for t in cancels(server)), "the head goal was not cancelled\n" + server.log()


def the_loop_runs_again(diagnostics, set_mode, node, server) -> None:
    ended = time.monotonic()
    wait_until(lambda: any(loop_entry(m).message == "running" for m in diagnostics.since(ended)), 5,
               "the loop was not reported running again\n" + node.log())
    assert "the control loop ticks again after a stall" in node.log()
    before = len(goal_lines(server))
    assert set_mode("location", 3.0, -0.5, 1.2).mode_set_success == 1
    wait_until(lambda: len(goal_lines(server)) > before, 10, "no goal after the hang\n" + node.log())
    worst = float(dict((v.key, v.value) for v in loop_entry(diagnostics.latest()).values)["worst tick (ms)"])
    print(f"hang: running again {time.monotonic() - ended:.2f} s after the hang ended; worst tick {worst:.0f} ms")
    assert worst >= (HANG_S - 0.5) * 1e3 and math.isfinite(worst)
