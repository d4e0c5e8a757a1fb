"""The master-restart choice through roslaunch: the node exits 3, the launch file's respawn brings it back.

``launch/overtAttention.launch`` is run with the real ``roslaunch`` against a bare master on a free
port (as on the robot, where the master runs on its own). The master is killed and a new one
started on the same port; the node notices the new master (its pid changed), exits with code 3,
roslaunch respawns it after ``respawn_delay``, and the new process registers with the new master
and answers the service there, with the private parameters the launch file gave the first one
(``platform:=simulator`` here: roslaunch sets ``<param>`` values only once, on the first master, so
the launch file passes them as ``_name:=value`` arguments that every start sets again).
"""

from __future__ import annotations

import re
import signal
import subprocess
import time
import xmlrpc.client

import pytest

from conftest import Process, child_env, free_port, start_master, wait_until

pytestmark = pytest.mark.ros


def node_pid(uri: str):
    """The pid of /overtAttention as registered with the master at ``uri`` (None when not there)."""
    try:
        code, _, node_uri = xmlrpc.client.ServerProxy(uri).lookupNode("/test", "/overtAttention")
        if code != 1:
            return None
        code, _, pid = xmlrpc.client.ServerProxy(node_uri).getPid("/test")
        return int(pid) if code == 1 else None
    except (OSError, xmlrpc.client.Error):
        return None


def service_answers(env) -> bool:
    call = subprocess.run(["rosservice", "call", "/overtAttention/set_mode", "--", "disabled", "0", "0", "0"],
                          capture_output=True, text=True, env=env, timeout=30)
    return "mode_set_success: 1" in call.stdout


def master_with_run_id(name: str, port: int) -> Process:
    master = start_master(name, port)
    xmlrpc.client.ServerProxy(f"http://127.0.0.1:{port}").setParam("/test", "/run_id", f"respawn-{name}")
    return master


def test_roslaunch_respawns_the_node_after_the_master_restarted():
    port = free_port()
    uri = f"http://127.0.0.1:{port}"
    env = child_env(ROS_MASTER_URI=uri)
    master = master_with_run_id("master-respawn-1", port)
    launch = Process("roslaunch-respawn", ["roslaunch", "--no-summary", "overt_attention", "overtAttention.launch",
                                                  "platform:=simulator"],
                     ROS_MASTER_URI=uri)
    second = None
    try:
        wait_until(lambda: node_pid(uri) is not None, 40, "the node did not register\n" + launch.log(), 0.2)
        first_pid = node_pid(uri)
        assert service_answers(env), launch.log()
        time.sleep(1.5)  # the node has seen the first master's pid
        master.stop()
        restart = time.monotonic()
        time.sleep(1.0)
        second = master_with_run_id("master-respawn-2", port)
        wait_until(lambda: node_pid(uri) not in (None, first_pid), 40,
                   "no new node registered with the new master\n" + launch.log(), 0.2)
        wait_until(lambda: service_answers(env), 20, "the respawned node does not answer\n" + launch.log(), 0.5)
        back_s = time.monotonic() - restart
        print(f"\nrespawn: node pid {first_pid} -> {node_pid(uri)}; serving again {back_s:.1f} s after the "
              f"master was stopped")
        log = launch.log()
        assert "exiting with code 3" in log and "process has died" in log and "exit code 3" in log, log[-3000:]
        starts = log.split("initialisation complete")
        assert len(starts) == 3, "not started exactly twice"
        platforms = re.findall(r"platform +(\w+)", log)
        print(f"respawn: platform of each start {platforms}")
        assert platforms == ["simulator", "simulator"], "the respawned node lost its private parameters"
        assert back_s < 40
    finally:
        code = launch.stop(signal.SIGINT)
        (second or master).stop()
        master.stop()
    assert code == 0, launch.log()[-3000:]
