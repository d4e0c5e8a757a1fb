#!/usr/bin/env python3
"""Benchmark of the node shell over a real master: set_mode latency, idle CPU, status rate.

Baseline, measured in the same run: a minimal rospy service whose handler does nothing, called the
same way. The node's latency is printed next to it as a ratio; the targets are a set_mode answer in
≤ 20 ms (median and 95th percentile) and close to no CPU in disabled mode.

Run: ``.venv/bin/python bench/bench_node.py``
"""

from __future__ import annotations

import os
import sys
import textwrap
import time

import numpy as np

from _ros_stack import VENV_BIN, RosStack  # noqa: E402  (the bench folder is on sys.path)
CALLS = 200


def cpu_seconds(pid: int) -> float:
    fields = open(f"/proc/{pid}/stat").read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def main() -> int:
    baseline_server = textwrap.dedent(
        """
        import rospy
        import overt_attention.ros.messages as m
        rospy.init_node("baseline_service")
        rospy.Service("/baseline/set_mode", m.setMode, lambda request: m.setModeResponse(1))
        rospy.spin()
        """
    )
    with RosStack("bench-node") as stack:
        stack.start([str(VENV_BIN / "overt-attention"), "standin-robot"])
        node = stack.start([str(VENV_BIN / "overt-attention"), "node"])
        stack.start([str(VENV_BIN / "python"), "-c", baseline_server])

        import rospy

        from overt_attention.ros.messages import Status, setMode

        rospy.init_node("bench_node", anonymous=True, disable_signals=True)
        for name in ("/overtAttention/set_mode", "/baseline/set_mode"):
            rospy.wait_for_service(name, timeout=30)
        statuses = []
        rospy.Subscriber("/overtAttention/mode", Status, lambda msg: statuses.append(time.monotonic()), queue_size=50)
        time.sleep(2.0)

        def latencies_ms(name: str, requests) -> np.ndarray:
            call = rospy.ServiceProxy(name, setMode, persistent=True)
            out = []
            for request in requests:
                start_s = time.perf_counter()
                answer = call(*request)
                out.append((time.perf_counter() - start_s) * 1000.0)
                if answer.mode_set_success != 1:
                    raise RuntimeError(f"{name} refused {request}")
            call.close()
            return np.array(out)

        modes = [("location", 3.0, 3.0, 1.0), ("disabled", 0.0, 0.0, 0.0), ("location", 2.0, -1.0, 0.5)]
        requests = [modes[i % len(modes)] for i in range(CALLS)]
        baseline = latencies_ms("/baseline/set_mode", requests)
        node_ms = latencies_ms("/overtAttention/set_mode", requests)
        print(f"set_mode latency over {CALLS} calls (persistent connection), ms:")
        print(f"{'':24s}{'median':>8s}{'p95':>8s}{'max':>8s}")
        for label, values in (("baseline empty service", baseline), ("overtAttention", node_ms)):
            print(f"{label:24s}{np.median(values):8.2f}{np.percentile(values, 95):8.2f}{values.max():8.2f}")
        print(f"ratio node/baseline: median {np.median(node_ms) / np.median(baseline):.2f}, "
              f"p95 {np.percentile(node_ms, 95) / np.percentile(baseline, 95):.2f}")
        print(f"target: median and p95 <= 20 ms -> {'met' if np.percentile(node_ms, 95) <= 20.0 else 'NOT met'}")

        rospy.ServiceProxy("/overtAttention/set_mode", setMode)("disabled", 0.0, 0.0, 0.0)
        time.sleep(2.0)
        window_s = 10.0
        cpu0, t0 = cpu_seconds(node.pid), time.monotonic()
        statuses.clear()
        time.sleep(window_s)
        share = (cpu_seconds(node.pid) - cpu0) / (time.monotonic() - t0)
        rate = len(statuses) / window_s
        print(f"disabled mode, {window_s:.0f} s: node CPU {share:.1%} of one core "
              f"(the original: about 100 %); status rate {rate:.1f} Hz (configured 10 Hz)")
        return 0


if __name__ == "__main__":
    sys.exit(main())
