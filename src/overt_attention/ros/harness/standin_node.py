"""A stand-in for the node that answers every set_mode with 1 and never moves the head.

It proves the harness can fail: the modes whose checks look at behaviour (location, social,
scanning, seeking) must come out FAILED against it, although every service call succeeds.
"""

from __future__ import annotations

import sys
from typing import List, Optional


def run(argv: Optional[List[str]] = None) -> int:
    import rospy

    from ..messages import Status, setMode, setModeResponse

    rospy.init_node("overtAttention")
    state = {"mode": "disabled"}
    status = rospy.Publisher("/overtAttention/mode", Status, queue_size=5)

    def on_set_mode(request):
        state["mode"] = request.state
        return setModeResponse(1)

    rospy.Service("/overtAttention/set_mode", setMode, on_set_mode)
    rate = rospy.Rate(10)
    while not rospy.is_shutdown():
        try:
            status.publish(Status(state["mode"], 1 if state["mode"] in ("seeking", "scanning") else -1))
            rate.sleep()
        except rospy.ROSException:
            break
    return 0


if __name__ == "__main__":
    sys.exit(run())
