#!/usr/bin/env python3
"""How costs grow with the input: faces per message, attention-memory entries, image size.

    .venv/bin/python bench/bench_growth.py [--quick]

In-process, one core, the node's own code without the transport:

* faces 1 / 10 / 100 / 1,000 per message: deserialising the wire message, converting it
  (``faces_from_msg``) and one social-mode controller step with it;
* attention memory 10 / 1,000 entries: rendering the memory over a saliency map's viewing rays;
* images 320 x 240 to 1280 x 960: deserialising an ``rgb8`` Image and converting it
  (``image_from_msg``).

Each row's baseline is the smallest size of its series measured in the same run, so the ratio is
the growth; the note gives the size ratio (the ratio of a linear cost). Times are this process's
CPU time (the code's own cost; on a shared machine wall time also counts the waits for a core).
"""

from __future__ import annotations

import io
import math
from typing import Callable, List, Sequence

import numpy as np

from _harness import REPO, Row, cli, median_call_ms  # noqa: E402  (the bench folder is on sys.path)

import sys  # noqa: E402

sys.path.insert(0, str(REPO / "build" / "python"))

from geometry_msgs.msg import Point  # noqa: E402
from sensor_msgs.msg import Image  # noqa: E402

from overt_attention.settings.config import DEFAULT_CONFIG_PATH, load_config  # noqa: E402
from overt_attention.control.controller import AttentionController  # noqa: E402
from overt_attention.perception.geometry import CameraModel  # noqa: E402
from overt_attention.attention.memory import AttentionMemory, MemoryConfig, map_rays_camera  # noqa: E402
from overt_attention.ros import conversions as conv  # noqa: E402
from overt_attention.ros.messages import face_detection_msg_file  # noqa: E402
from overt_attention.types import JointStateSample, Percepts, RobotPose  # noqa: E402

FACE_COUNTS = (1, 10, 100, 1000)
MEMORY_ENTRIES = (10, 1000)
IMAGE_SIZES = ((320, 240), (640, 480), (1280, 960))
MEMORY_MAP_SHAPE = (48, 64)  # the saliency map of a 640 x 480 frame (64 px wide, the default)


def _serialised(msg) -> bytes:
    buffer = io.BytesIO()
    msg.serialize(buffer)
    return buffer.getvalue()


def face_message(count: int, rng: np.random.Generator) -> face_detection_msg_file:
    msg = face_detection_msg_file()
    for i in range(count):
        msg.face_label_id.append(str(i + 1))
        msg.centroids.append(Point(float(rng.uniform(0, 640)), float(rng.uniform(0, 480)), float(rng.uniform(0.8, 4.0))))
        msg.width.append(float(rng.uniform(20, 90)))
        msg.height.append(float(rng.uniform(20, 90)))
        msg.mutualGaze.append(bool(rng.random() < 0.3))
    return msg


def social_per_message_ms(count: int, repeats: int) -> float:
    """Deserialise + convert + one social step, per face message of ``count`` faces."""
    rng = np.random.default_rng(count)
    wires = [_serialised(face_message(count, rng)) for _ in range(8)]
    controller = AttentionController(load_config(DEFAULT_CONFIG_PATH))
    joints, pose = JointStateSample(0.0, -0.2, 0.0), RobotPose(0.0, 0.0, 0.0, 0.0)
    controller.step(Percepts(joints=joints, pose=pose), 0.0)
    if not controller.set_mode("social").success:
        raise RuntimeError("social mode refused")
    tick = [0]

    def one() -> None:
        tick[0] += 1
        now = tick[0] / 15.0
        msg = face_detection_msg_file().deserialize(wires[tick[0] % len(wires)])
        faces = conv.faces_from_msg(msg, now)
        controller.step(Percepts(joints=JointStateSample(now, -0.2, 0.0), pose=RobotPose(now, 0.0, 0.0, 0.0),
                                 faces=faces), now)

    return median_call_ms(one, repeats, warmup=3, clock="cpu")


def memory_render_ms(entries: int, repeats: int) -> float:
    memory = AttentionMemory(MemoryConfig(habituation_frames=10**6, ior_frames=10**6, habituation_time_s=None,
                                          ior_time_s=None, patch_radius_deg=5.0))
    rng = np.random.default_rng(entries)
    for k in range(entries):
        memory.observe_frame(k / 30.0)
        memory.attend(float(rng.uniform(-math.pi, math.pi)), float(rng.uniform(-0.3, 0.3)))
    model = CameraModel.from_fov(640, 480, 56.3, 43.7, projection="pinhole")
    rays = map_rays_camera(model, MEMORY_MAP_SHAPE)
    if len(memory) != entries:
        raise RuntimeError(f"the memory holds {len(memory)} entries, not {entries}")
    return median_call_ms(lambda: memory.render(rays), repeats, clock="cpu")


def image_conversion_ms(width: int, height: int, repeats: int) -> float:
    msg = Image(height=height, width=width, encoding="rgb8", step=width * 3)
    msg.data = np.random.default_rng(0).integers(0, 255, (height, width, 3), dtype=np.uint8).tobytes()
    wire = _serialised(msg)
    return median_call_ms(lambda: conv.image_from_msg(Image().deserialize(wire), 0.0), repeats, clock="cpu")


def growth_rows(series: str, labels: Sequence[str], sizes: Sequence[float], fn: Callable[[int], float]) -> List[Row]:
    times = [fn(i) for i in range(len(labels))]
    rows = []
    for label, size, ms in zip(labels, sizes, times):
        rows.append(Row("growth", f"{series} {label}", ms, "ms", times[0], labels[0],
                        note=f"size x{size / sizes[0]:g}"))
        print(f"{series} {label}: {ms:.4f} ms (x{ms / times[0]:.2f} for x{size / sizes[0]:g} the size)")
    return rows


def run(quick: bool) -> List[Row]:
    repeats = 3 if quick else 60
    rows = growth_rows("faces per message:", [f"{n} face(s)" for n in FACE_COUNTS], FACE_COUNTS,
                       lambda i: social_per_message_ms(FACE_COUNTS[i], max(2, repeats // (1 + i))))
    rows += growth_rows("attention memory:", [f"{n} entries" for n in MEMORY_ENTRIES], MEMORY_ENTRIES,
                        lambda i: memory_render_ms(MEMORY_ENTRIES[i], max(2, repeats // (1 + 3 * i))))
    rows += growth_rows("image conversion:", [f"{w}x{h}" for w, h in IMAGE_SIZES], [w * h for w, h in IMAGE_SIZES],
                        lambda i: image_conversion_ms(*IMAGE_SIZES[i], repeats))
    return rows


if __name__ == "__main__":
    cli(run, __doc__)
