"""A head action server that misbehaves on purpose: rejects, aborts or never finishes goals.

Run by the fault tests as a process of its own (so that killing it is a server dying). Prints one
line per goal: ``goal <wall time> <what it did>``, and one per cancel request: ``cancel <wall time>``.
"""

import argparse
import sys
import time

import actionlib
import rospy
from control_msgs.msg import FollowJointTrajectoryAction


def main() -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument("action")
    parser.add_argument("--reject", type=int, default=0, help="reject the first N goals")
    parser.add_argument("--abort", type=int, default=0, help="then abort the next N goals")
    parser.add_argument("--hang", action="store_true", help="accept every goal and never finish it")
    parser.add_argument("--deaf", action="store_true", help="print cancel requests but leave the goal as it is")
    args = parser.parse_args(rospy.myargv()[1:])
    rospy.init_node("faulty_head_server", anonymous=True)
    count = [0]

    def on_goal(handle) -> None:
        count[0] += 1
        n = count[0]
        if n <= args.reject:
            what = "rejected"
            handle.set_rejected()
        elif n <= args.reject + args.abort:
            what = "aborted"
            handle.set_accepted()
            handle.set_aborted()
        elif args.hang:
            what = "hanging"
            handle.set_accepted()
        else:
            what = "succeeded"
            handle.set_accepted()
            handle.set_succeeded()
        print(f"goal {time.monotonic():.3f} {what}", flush=True)

    def on_cancel(handle) -> None:
        print(f"cancel {time.monotonic():.3f}", flush=True)
        if not args.deaf:
            handle.set_canceled()

    server = actionlib.ActionServer(args.action, FollowJointTrajectoryAction, on_goal, on_cancel, auto_start=False)
    server.start()
    print("server up", flush=True)
    rospy.spin()
    return 0


if __name__ == "__main__":
    sys.exit(main())
