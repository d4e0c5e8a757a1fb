#!/usr/bin/env python3
"""Build the simulator's mesh-free Pepper model from the URDF that the ``qibullet`` package installs.

Usage::

    python tools/build_sim_model.py build/sim/pepper_nomesh.urdf

The ``qibullet`` wheel ships Pepper's URDF as plain text next to an installer for its meshes. The
meshes are encrypted and licence-bound: this tool never opens, extracts or refers to them. It reads
only the URDF and writes a copy in which

* every joint (name, type, parent, child, origin, axis, limits) is kept as it is;
* every link keeps its name and inertial data; sensor frames (``CameraTop_frame``,
  ``CameraTop_optical_frame``, ...) stay where they are;
* every ``<visual>`` and ``<collision>`` element (they point at the mesh files) is dropped and the
  main links get simple boxes, cylinders and spheres of about Pepper's size instead.

The output goes to an ignored build folder; nothing of the URDF belongs in the repository. The
``qibullet`` package is located without importing it (importing it may start its mesh installer).
"""

from __future__ import annotations

import argparse
import importlib.util
import logging
import sys
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Dict, List, Optional, Tuple

LOGGER = logging.getLogger("build_sim_model")

#: Relative path of Pepper's URDF inside the installed ``qibullet`` package.
URDF_IN_PACKAGE = Path("robot_data") / "pepper.urdf"

WHITE = "0.92 0.92 0.92 1"
GREY = "0.35 0.35 0.38 1"
DARK = "0.12 0.12 0.14 1"

# (link, shape, dimensions in metres, origin xyz, origin rpy, colour).
# Dimensions: box (x, y, z) full sizes, cylinder (radius, length) along z, sphere (radius,).
# Link frames: the base_link is on the floor; Tibia 0.334 m above it; Pelvis at the knee (same
# place), Hip 0.268 m higher, torso 0.079 m above the hip; Head on the HeadYaw/HeadPitch axes
# 0.3089 m above the torso, with the top camera at (0.086, 0, 0.163) in the head frame (kept
# outside the head sphere below so that the camera never looks out of the inside of a shape).
Shape = Tuple[str, str, Tuple[float, ...], Tuple[float, float, float], Tuple[float, float, float], str]
BODY_SHAPES: Tuple[Shape, ...] = (
    ("Tibia", "cylinder", (0.23, 0.26), (0.0, 0.0, -0.19), (0.0, 0.0, 0.0), WHITE),
    ("Tibia", "cylinder", (0.12, 0.20), (0.0, 0.0, 0.04), (0.0, 0.0, 0.0), WHITE),
    ("Pelvis", "cylinder", (0.10, 0.26), (0.0, 0.0, 0.134), (0.0, 0.0, 0.0), WHITE),
    ("Hip", "sphere", (0.11,), (0.0, 0.0, 0.02), (0.0, 0.0, 0.0), WHITE),
    ("torso", "box", (0.20, 0.26, 0.26), (-0.02, 0.0, 0.14), (0.0, 0.0, 0.0), WHITE),
    ("torso", "box", (0.02, 0.22, 0.15), (0.085, 0.0, 0.16), (0.0, -0.5236, 0.0), DARK),
    ("Neck", "cylinder", (0.04, 0.08), (0.0, 0.0, -0.03), (0.0, 0.0, 0.0), GREY),
    ("Head", "sphere", (0.085,), (-0.005, 0.0, 0.105), (0.0, 0.0, 0.0), WHITE),
    ("LBicep", "cylinder", (0.045, 0.17), (0.09, 0.0, 0.0), (0.0, 1.5708, 0.0), WHITE),
    ("RBicep", "cylinder", (0.045, 0.17), (0.09, 0.0, 0.0), (0.0, 1.5708, 0.0), WHITE),
    ("LForeArm", "cylinder", (0.035, 0.15), (0.075, 0.0, 0.0), (0.0, 1.5708, 0.0), WHITE),
    ("RForeArm", "cylinder", (0.035, 0.15), (0.075, 0.0, 0.0), (0.0, 1.5708, 0.0), WHITE),
    ("l_wrist", "box", (0.09, 0.03, 0.06), (0.05, 0.0, 0.0), (0.0, 0.0, 0.0), WHITE),
    ("r_wrist", "box", (0.09, 0.03, 0.06), (0.05, 0.0, 0.0), (0.0, 0.0, 0.0), WHITE),
    ("WheelFL_link", "sphere", (0.07,), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), DARK),
    ("WheelFR_link", "sphere", (0.07,), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), DARK),
    ("WheelB_link", "sphere", (0.07,), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), DARK),
)

#: Links that must exist in the source URDF for the simulator to work.
REQUIRED_LINKS = ("base_link", "torso", "Neck", "Head", "CameraTop_frame", "CameraTop_optical_frame")
REQUIRED_JOINTS = ("HeadYaw", "HeadPitch")


class ModelBuildError(RuntimeError):
    """The source URDF is missing or does not describe the robot the simulator expects."""


def find_qibullet_urdf() -> Path:
    """Path of ``pepper.urdf`` inside the installed ``qibullet`` package (found without importing it)."""
    spec = importlib.util.find_spec("qibullet")
    if spec is None or not spec.submodule_search_locations:
        raise ModelBuildError(
            "the `qibullet` package is not installed; install it with `pip install --no-deps qibullet` "
            "(its URDF is read, nothing else of it is used)"
        )
    for location in spec.submodule_search_locations:
        candidate = Path(location) / URDF_IN_PACKAGE
        if candidate.is_file():
            return candidate
    raise ModelBuildError(
        f"`qibullet` is installed at {list(spec.submodule_search_locations)} but has no {URDF_IN_PACKAGE}"
    )


def _fmt(values: Tuple[float, ...]) -> str:
    return " ".join(f"{v:.6g}" for v in values)


def _geometry(parent: ET.Element, shape: str, dims: Tuple[float, ...]) -> None:
    geometry = ET.SubElement(parent, "geometry")
    if shape == "box":
        ET.SubElement(geometry, "box", size=_fmt(dims))
    elif shape == "cylinder":
        ET.SubElement(geometry, "cylinder", radius=f"{dims[0]:.6g}", length=f"{dims[1]:.6g}")
    elif shape == "sphere":
        ET.SubElement(geometry, "sphere", radius=f"{dims[0]:.6g}")
    else:  # pragma: no cover - the table above is fixed
        raise ValueError(f"unknown shape {shape!r}")


def _add_shape(link: ET.Element, shape: Shape, index: int) -> None:
    _, kind, dims, xyz, rpy, colour = shape
    visual = ET.SubElement(link, "visual")
    ET.SubElement(visual, "origin", xyz=_fmt(xyz), rpy=_fmt(rpy))
    _geometry(visual, kind, dims)
    material = ET.SubElement(visual, "material", name=f"{link.get('name')}_{index}")
    ET.SubElement(material, "color", rgba=colour)
    collision = ET.SubElement(link, "collision")
    ET.SubElement(collision, "origin", xyz=_fmt(xyz), rpy=_fmt(rpy))
    _geometry(collision, kind, dims)


def strip_meshes(root: ET.Element) -> Dict[str, int]:
    """Remove every visual and collision element, add the primitive body, return counts."""
    removed = 0
    materials_removed = 0
    for material in list(root.findall("material")):  # top-level materials may name mesh textures
        root.remove(material)
        materials_removed += 1
    links = {link.get("name"): link for link in root.findall("link")}
    for link in links.values():
        for tag in ("visual", "collision"):
            for element in list(link.findall(tag)):
                link.remove(element)
                removed += 1
    added = 0
    for index, shape in enumerate(BODY_SHAPES):
        link = links.get(shape[0])
        if link is None:
            raise ModelBuildError(f"the source URDF has no link {shape[0]!r} to put a {shape[1]} on")
        _add_shape(link, shape, index)
        added += 1
    leftover = [m.get("filename") for m in root.iter("mesh")]
    if leftover:
        raise ModelBuildError(f"mesh references left after stripping: {leftover[:3]}")
    return {"removed": removed, "added": added, "materials_removed": materials_removed}


def check_robot(root: ET.Element, source: Path) -> None:
    """Check that the links and joints the simulator needs exist; name every missing one."""
    links = {link.get("name") for link in root.findall("link")}
    joints = {joint.get("name") for joint in root.findall("joint")}
    missing = [f"link {n!r}" for n in REQUIRED_LINKS if n not in links]
    missing += [f"joint {n!r}" for n in REQUIRED_JOINTS if n not in joints]
    if missing:
        raise ModelBuildError(f"{source}: missing {', '.join(missing)}")


def build(source: Path, output: Path) -> Dict[str, int]:
    """Read ``source``, write the mesh-free model to ``output``; return what was changed."""
    try:
        tree = ET.parse(source)
    except (OSError, ET.ParseError) as exc:
        raise ModelBuildError(f"cannot read the URDF {source}: {exc}") from exc
    root = tree.getroot()
    check_robot(root, source)
    counts = strip_meshes(root)
    root.insert(
        0,
        ET.Comment(
            " Generated by tools/build_sim_model.py from the URDF installed with qibullet: joints, "
            "limits, inertials and sensor frames as in the source; meshes replaced by primitives. "
            "Do not commit. "
        ),
    )
    ET.indent(tree, space="  ")
    output.parent.mkdir(parents=True, exist_ok=True)
    tree.write(output, encoding="utf-8", xml_declaration=True)
    counts["links"] = len(root.findall("link"))
    counts["joints"] = len(root.findall("joint"))
    return counts


def main(argv: Optional[List[str]] = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("output", type=Path, help="where to write the mesh-free URDF (e.g. build/sim/pepper_nomesh.urdf)")
    parser.add_argument("--source", type=Path, default=None, help="a Pepper URDF to read instead of qibullet's")
    args = parser.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(name)s: %(message)s")
    try:
        source = args.source if args.source is not None else find_qibullet_urdf()
        counts = build(source, args.output)
    except ModelBuildError as exc:
        LOGGER.error("%s", exc)
        return 1
    LOGGER.info(
        "wrote %s: %d links, %d joints; %d mesh elements dropped, %d primitives added",
        args.output, counts["links"], counts["joints"], counts["removed"], counts["added"],
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
