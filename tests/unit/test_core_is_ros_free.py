"""The core never imports ROS: every module outside ``overt_attention.ros`` imports with rospy blocked."""

import os
import pkgutil
import subprocess
import sys

import overt_attention
import overt_attention.config

BLOCKED = ("rospy", "actionlib", "genpy", "rosgraph", "std_msgs", "sensor_msgs", "geometry_msgs")


def core_modules():
    names = []
    # Walk the source tree only: the generated message classes (overt_attention.msg, .srv) are ROS.
    source_dir = os.path.dirname(overt_attention.config.__file__)
    for info in pkgutil.walk_packages([source_dir], "overt_attention."):
        if info.name.startswith("overt_attention.ros"):
            continue
        names.append(info.name)
    return sorted(set(names))


def test_core_modules_import_without_ros():
    modules = core_modules()
    assert "overt_attention.controller" in modules and "overt_attention.geometry" in modules
    program = (
        "import sys\n"
        f"for name in {BLOCKED!r}:\n"
        "    sys.modules[name] = None  # any import of it raises ImportError\n"
        f"import importlib\nfor m in {modules!r}:\n    importlib.import_module(m)\n"
        "print('ok', len(sys.modules))\n"
    )
    result = subprocess.run([sys.executable, "-c", program], capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    assert result.stdout.startswith("ok")
