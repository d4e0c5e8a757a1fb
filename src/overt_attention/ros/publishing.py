"""Publishing that survives shutdown: the one place a publisher's ``ROSException`` is swallowed."""

from __future__ import annotations

import rospy


def publish_unless_shutting_down(publisher: rospy.Publisher, message) -> bool:
    """Publish ``message``; False when rospy is shutting down (its publishers then raise ``ROSException``).

    Why: a timer or a control tick may publish while the node shuts down; that is not an error to
    report, and it must not escape into the supervised tick.
    """
    try:
        publisher.publish(message)
    except rospy.ROSException:
        return False
    return True
