"""tools/build_sim_model.py keeps Pepper's joints, limits and camera frames and drops every mesh."""

import importlib.util
import xml.etree.ElementTree as ET
from pathlib import Path

TOOL = Path(__file__).resolve().parents[2] / "tools" / "build_sim_model.py"


def _tool():
    spec = importlib.util.spec_from_file_location("build_sim_model", TOOL)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_built_model_keeps_joints_and_frames_and_has_no_mesh(tmp_path):
    tool = _tool()
    source = tool.find_qibullet_urdf()  # fails with a message naming `pip install --no-deps qibullet`
    output = tmp_path / "pepper_nomesh.urdf"
    assert tool.main([str(output)]) == 0
    src, out = ET.parse(source).getroot(), ET.parse(output).getroot()
    assert not list(out.iter("mesh"))
    joints_in = {j.get("name"): j for j in src.findall("joint")}
    joints_out = {j.get("name"): j for j in out.findall("joint")}
    assert joints_in.keys() == joints_out.keys()
    for name in ("HeadYaw", "HeadPitch", "CameraTop_sensor_fixedjoint"):
        a, b = joints_in[name], joints_out[name]
        assert a.find("origin").attrib == b.find("origin").attrib
        if a.find("limit") is not None:
            assert a.find("limit").attrib == b.find("limit").attrib
    assert float(joints_out["HeadYaw"].find("limit").get("upper")) == 2.08567
    links = {link.get("name") for link in out.findall("link")}
    assert {"CameraTop_frame", "CameraTop_optical_frame", "Head", "torso"} <= links
    assert len(list(out.iter("visual"))) == len(tool.BODY_SHAPES)


def test_a_source_without_the_head_is_refused(tmp_path):
    tool = _tool()
    bad = tmp_path / "bad.urdf"
    bad.write_text('<robot name="x"><link name="base_link"/></robot>')
    assert tool.main([str(tmp_path / "out.urdf"), "--source", str(bad)]) == 1
    try:
        tool.build(bad, tmp_path / "out.urdf")
    except tool.ModelBuildError as exc:
        assert "missing link 'torso'" in str(exc) and "joint 'HeadYaw'" in str(exc)
    else:
        raise AssertionError("no error for a URDF without a head")
