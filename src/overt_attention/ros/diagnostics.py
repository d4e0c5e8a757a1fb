"""Health entries as ``diagnostic_msgs/DiagnosticArray``, and the watch on the ROS master."""

from __future__ import annotations

import xmlrpc.client
from typing import List, Optional

import rospy
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue

from ..runtime.health import Entry

DIAGNOSTICS_TOPIC = "/diagnostics"
MASTER_CALL_TIMEOUT_S = 1.0


def diagnostics_msg(entries: List[Entry], stamp) -> DiagnosticArray:
    msg = DiagnosticArray()
    msg.header.stamp = stamp
    for entry in entries:
        status = DiagnosticStatus(level=int(entry.level), name=entry.name, message=entry.message,
                                  hardware_id="pepper")
        status.values = [KeyValue(key, value) for key, value in entry.values]
        msg.status.append(status)
    return msg


class _TimeoutTransport(xmlrpc.client.Transport):
    def make_connection(self, host):
        connection = super().make_connection(host)
        connection.timeout = MASTER_CALL_TIMEOUT_S
        return connection


class MasterWatch:
    """Notices a restarted master (its pid changes): the node then exits for roslaunch to respawn it.

    A restarted master has forgotten every registration; rospy does not register again, so the
    node would run on, unseen by new subscribers and callers. Exiting non-zero is simpler and
    certain: ``respawn="true"`` in the launch file starts a fresh node that registers.
    """

    def __init__(self, master_uri: str, caller_id: str) -> None:
        self._proxy = xmlrpc.client.ServerProxy(master_uri, transport=_TimeoutTransport())
        self._caller_id = caller_id
        self.first_pid: Optional[int] = None
        self.reachable = True

    def pid(self) -> Optional[int]:
        try:
            code, _message, pid = self._proxy.getPid(self._caller_id)
        except (OSError, xmlrpc.client.Error):
            return None
        return int(pid) if code == 1 else None

    def restarted(self) -> Optional[str]:
        """A sentence when the master was restarted since the first check, else None."""
        pid = self.pid()
        if pid is None:
            if self.reachable:
                rospy.logwarn("%s: the ROS master is not reachable; running on", rospy.get_name())
            self.reachable = False
            return None
        if not self.reachable:
            rospy.loginfo("%s: the ROS master is reachable again", rospy.get_name())
        self.reachable = True
        if self.first_pid is None:
            self.first_pid = pid
            return None
        if pid != self.first_pid:
            return f"the ROS master was restarted (pid {self.first_pid} -> {pid})"
        return None
