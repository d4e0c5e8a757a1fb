"""The core never imports ROS: every module outside ``overt_attention.ros`` imports with rospy blocked."""

import os
import pkgutil
import subprocess
import sys

import overt_attention

BLOCKED = ("rospy", "actionlib", "genpy", "rosgraph", "std_msgs", "sensor_msgs", "geometry_msgs")


def core_modules():
    names = []
    # Walk the source tree only: the generated message classes (overt_attention.msg, .srv) are ROS.
    source_dir = os.path.dirname(overt_attention.__file__)
    for info in pkgutil.walk_packages([source_dir], "overt_attention."):
        if info.name.startswith("overt_attention.ros"):
            continue
        names.append(info.name)
    return sorted(set(names))


def test_core_modules_import_without_ros():
    modules = core_modules()
    assert "overt_attention.control.controller" in modules and "overt_attention.perception.geometry" in modules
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


def _imported_names(path):
    """Every module named by an import statement anywhere in ``path`` (inside functions too)."""
    import ast

    tree = ast.parse(open(path, encoding="utf-8").read(), filename=path)
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                yield node.lineno, alias.name
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            yield node.lineno, node.module


def test_no_core_module_imports_ros_even_lazily():
    # An import inside a function runs only when called, so importing the module cannot catch it.
    source_dir = os.path.dirname(overt_attention.__file__)
    checked = 0
    problems = []
    for root, dirs, files in os.walk(source_dir):
        rel = os.path.relpath(root, source_dir)
        if rel == "ros" or rel.startswith("ros" + os.sep) or "__pycache__" in rel or rel.startswith(("msg", "srv")):
            continue
        for name in files:
            if not name.endswith(".py"):
                continue
            path = os.path.join(root, name)
            checked += 1
            for lineno, module in _imported_names(path):
                if module.split(".")[0] in BLOCKED:
                    problems.append(f"{os.path.relpath(path, source_dir)}:{lineno} imports {module}")
    assert checked >= 40
    assert not problems, problems


def test_the_lazy_import_scan_sees_imports_inside_functions(tmp_path):
    path = tmp_path / "m.py"
    path.write_text("def f():\n    import rospy\n    from sensor_msgs.msg import Image\n")
    assert [m for _, m in _imported_names(str(path))] == ["rospy", "sensor_msgs.msg"]
