"""Scanning mode, tick by tick with a fake clock, in a synthetic world-fixed scene.

The scene is a dark room with bright discs at fixed world directions; each camera frame is
rendered from the head pose and base heading of the moment, so items stay put in the world while
the head and the base move. The controller's real motion layer moves a simulated head plant.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import List, Optional, Sequence

import numpy as np
import pytest

from overt_attention.settings.config import DEFAULT_CONFIG_PATH, load_config
from overt_attention.control.controller import AttentionController
from overt_attention.perception.geometry import direction_from_angles
from overt_attention.attention.memory import map_rays_camera, map_rays_world
from overt_attention.modes.registry import MODE_TABLE
from overt_attention.modes.scanning import ScanningMode
from overt_attention.sim.plants import HeadPlant
from overt_attention.types import (
    CameraFrame,
    Face,
    FaceFrame,
    HeadPose,
    ModeName,
    ModeStatus,
    Percepts,
    RobotPose,
)

CAMERA_RATE_HZ = 30.0
IMAGE_SIZE_PX = (160, 120)


def table():
    return {**MODE_TABLE, ModeName.SCANNING: ScanningMode}


def config(**overrides):
    return load_config(DEFAULT_CONFIG_PATH, {k: str(v) for k, v in overrides.items()})


@dataclass(frozen=True)
class Item:
    """A bright disc at a world direction (degrees), of angular radius ``radius_deg``."""

    yaw_deg: float
    pitch_deg: float
    level: float = 1.0
    radius_deg: float = 2.0


class Scene:
    """Renders world-fixed discs into the camera for a head pose and base heading."""

    def __init__(self, items: Sequence[Item], controller: AttentionController, *, background: float = 0.15):
        self.items = list(items)
        self.model = controller.resolver.camera_model(*IMAGE_SIZE_PX)
        self.rays = map_rays_camera(self.model, (IMAGE_SIZE_PX[1], IMAGE_SIZE_PX[0]))
        self.background = background

    def render(self, head: HeadPose, heading_rad: float, stamp_s: float) -> CameraFrame:
        world = map_rays_world(self.rays, head, heading_rad)
        grey = np.full(world.shape[:2], self.background)
        for item in self.items:
            u = direction_from_angles(math.radians(item.yaw_deg), math.radians(item.pitch_deg))
            grey[world @ u >= math.cos(math.radians(item.radius_deg))] = item.level
        pixels = np.repeat((grey * 255).astype(np.uint8)[:, :, None], 3, axis=2)
        return CameraFrame(stamp_s, pixels)

    def item_at(self, yaw_world_rad: float, pitch_rad: float, tolerance_deg: float = 4.0) -> Optional[int]:
        """Index of the item nearest to a world direction, if within the tolerance."""
        u = direction_from_angles(yaw_world_rad, pitch_rad)
        best, best_angle = None, math.radians(tolerance_deg)
        for k, item in enumerate(self.items):
            v = direction_from_angles(math.radians(item.yaw_deg), math.radians(item.pitch_deg))
            angle = math.acos(min(1.0, float(u @ v)))
            if angle <= best_angle:
                best, best_angle = k, angle
        return best


class Rig:
    """Controller + head plant + scene, stepped at the camera rate (one new image per tick)."""

    def __init__(self, items: Sequence[Item], *, heading_rad: float = 0.0, head: Optional[HeadPose] = None,
                 **overrides):
        self.controller = AttentionController(config(**overrides), mode_table=table())
        self.scene = Scene(items, self.controller)
        self.plant = HeadPlant(initial=HeadPose(-0.2, 0.0))
        self.heading_rad = heading_rad
        self.now_s = 0.0
        self.joints = self.plant.step(0.0)
        self.faces: Optional[FaceFrame] = None
        self.statuses: List[ModeStatus] = []
        self.decisions = []
        self.step()  # the disabled mode's first tick
        assert self.controller.set_mode("scanning").success
        if head is not None:  # the head where another mode (or a hand) left it
            self.plant = HeadPlant(initial=head)

    @property
    def mode(self) -> ScanningMode:
        return self.controller.active_mode  # type: ignore[return-value]

    def step(self, *, image: bool = True) -> None:
        self.joints = self.plant.step(self.now_s)
        frame = self.scene.render(self.joints.pose, self.heading_rad, self.now_s) if image else None
        percepts = Percepts(joints=self.joints, pose=RobotPose(self.now_s, 0.0, 0.0, self.heading_rad),
                            image=frame, faces=self.faces)
        decision = self.controller.step(percepts, self.now_s)
        if decision.head is not None:
            self.plant.set_trajectory(decision.head)
        self.statuses.append(decision.status)
        self.decisions.append(decision)
        self.now_s += 1.0 / CAMERA_RATE_HZ

    def run(self, seconds: float, **kwargs) -> None:
        for _ in range(int(round(seconds * CAMERA_RATE_HZ))):
            self.step(**kwargs)


FIVE_PLUS = [
    Item(-24.0, -4.0, 0.95), Item(-10.0, -12.0, 1.0), Item(3.0, -3.0, 0.9),
    Item(14.0, -11.0, 0.85), Item(26.0, -5.0, 0.8), Item(-2.0, -14.0, 0.75),
]


def visited_items(rig: Rig) -> List[Optional[int]]:
    return [rig.scene.item_at(f.yaw_world_rad, f.pitch_rad) for f in rig.mode.shifts]


def test_inhibition_of_return_visits_every_item_before_any_repeat():
    rig = Rig(FIVE_PLUS)
    n = len(FIVE_PLUS)
    rig.run(12.0)
    visits = visited_items(rig)
    first = visits[:n]
    assert len(visits) > n + 2                    # the run did come back to items
    assert None not in visits                     # every shift lands on an item
    assert sorted(first) == list(range(n))        # all N items in the first N shifts, none twice


def test_shifts_respect_the_dwell_and_wait_for_the_head():
    rig = Rig(FIVE_PLUS, scanDwell=0.8)
    rig.run(8.0)
    times = [f.decided_s for f in rig.mode.shifts]
    assert len(times) >= 5
    gaps = np.diff(times)
    assert float(gaps.min()) >= 0.8 - 1e-9
    assert float(gaps.max()) < 0.8 + 0.8  # a 0.4-0.6 s shift plus at most a frame or two


def test_scan_range_is_never_left():
    # Items outside the range (far left, far up, below the horizon) and one inside.
    items = [Item(60.0, -5.0, 1.0), Item(5.0, -35.0, 1.0), Item(-10.0, 15.0, 1.0), Item(10.0, -8.0, 0.5),
             Item(-20.0, -2.0, 0.6)]
    rig = Rig(items)
    rig.run(10.0)
    settings = rig.mode.settings
    assert rig.mode.shifts
    for focus in rig.mode.shifts:
        assert settings.contains(focus.goal), focus
    for decision in rig.decisions:
        if decision.head is not None:
            for p in decision.head.points:
                assert settings.contains(HeadPose(p.pitch_rad, p.yaw_rad), 1e-6), p
    targets = {rig.scene.item_at(f.yaw_world_rad, f.pitch_rad) for f in rig.mode.shifts}
    assert targets <= {3, 4, None}
    assert 3 in targets and 4 in targets


@pytest.mark.parametrize("yaw_deg, pitch_deg", [(62.7, -10.0), (-80.0, 0.0), (0.0, 20.0), (-45.0, -38.0)])
def test_a_head_left_outside_the_range_comes_back_into_it_and_scans(yaw_deg, pitch_deg):
    # Another mode may leave the head where the camera sees nothing of the scan range (the harness
    # runs scanning after social with the head at 62.7 deg of yaw).
    rig = Rig(FIVE_PLUS, head=HeadPose(math.radians(pitch_deg), math.radians(yaw_deg)))
    rig.run(1.5)
    settings = rig.mode.settings
    assert settings.contains(rig.joints.pose, math.radians(1.0)), rig.joints.pose
    rig.run(6.0)
    visits = [v for v in visited_items(rig) if v is not None]
    assert len(set(visits)) >= 4  # and the scan goes on there
    assert all(settings.contains(f.goal) for f in rig.mode.shifts)


def _inside_custom_range(pose: HeadPose) -> bool:
    return abs(pose.yaw_rad) <= math.radians(10) + 1e-6 and math.radians(-8) - 1e-6 <= pose.pitch_rad <= 1e-6


def test_custom_scan_range():
    rig = Rig(FIVE_PLUS, scanYawRange="-10 10", scanPitchRange="-8 0")
    rig.run(6.0)
    assert rig.mode.settings.yaw_range_rad == pytest.approx((math.radians(-10), math.radians(10)))
    assert rig.mode.settings.pitch_range_rad == pytest.approx((math.radians(-8), 0.0))
    assert len(rig.mode.shifts) >= 5  # the scan went on inside the narrow range
    assert all(_inside_custom_range(focus.goal) for focus in rig.mode.shifts)
    # The head starts outside the range. One item (yaw 3, pitch -3) lies inside it: the gaze goes to its
    # centre and, nothing new being left in the range, looks back at it from there (the same goal, so
    # the head need not move again); every head trajectory planned ends inside the range.
    finals = [d.head.final for d in rig.decisions if d.head is not None]
    assert len(finals) >= 1 and all(_inside_custom_range(pose) for pose in finals)
    assert all(rig.scene.item_at(f.yaw_world_rad, f.pitch_rad) == 2 for f in rig.mode.shifts)
    # The same scene under the default range does leave the narrow one: the setting is what kept it in.
    default = Rig(FIVE_PLUS)
    default.run(6.0)
    assert any(not _inside_custom_range(focus.goal) for focus in default.mode.shifts)


def test_inhibited_places_stay_inhibited_after_a_base_turn_and_back():
    items = FIVE_PLUS[:5]
    rig = Rig(items)
    rig.run(2.0)
    visited = [i for i in visited_items(rig) if i is not None]
    assert len(visited) >= 2
    inhibited = visited[:2]
    memory = rig.mode.memory
    shifts_before = len(rig.mode.shifts)
    # Turn the base by 90 degrees to the left and back (0.5 s), images arriving all the while.
    for heading_deg in list(np.linspace(0, 90, 8)[1:]) + list(np.linspace(90, 0, 8)[1:]):
        rig.heading_rad = math.radians(heading_deg)
        rig.step()
        assert rig.mode.last_head_moving            # the camera turns: no motion channel, no shift
    assert len(rig.mode.shifts) == shifts_before
    for k in inhibited:
        item = items[k]
        penalty, blocked = memory.state_of(math.radians(item.yaw_deg), math.radians(item.pitch_deg))
        assert blocked or penalty >= 1.0, (k, penalty, blocked)  # a map in [0, 1] plus no face: gone
    rig.run(2.0)
    later = [rig.scene.item_at(f.yaw_world_rad, f.pitch_rad) for f in list(rig.mode.shifts)[shifts_before:]]
    assert len(later) >= 2
    assert not set(later[:2]) & set(inhibited)
    assert set(later[:2]) <= set(range(len(items))) - set(inhibited)


def _face(label: str, x_px: float, y_px: float, *, width_px: float = 16.0, mutual: bool = False,
          depth_m: float = 0.0) -> Face:
    return Face(label, x_px, y_px, depth_m, width_px, width_px, mutual)


def test_a_face_wins_over_brighter_objects():
    rig = Rig(FIVE_PLUS)
    # A dim patch where the face is (faces are not bright in this scene) at yaw -15, pitch -5 deg.
    rig.scene.items.append(Item(-15.0, -5.0, 0.35, radius_deg=1.5))
    x_px, y_px = rig.scene.model.angles_to_pixel(math.radians(-15.0), math.radians(-5.0 + 11.46))
    for _ in range(3):
        rig.faces = FaceFrame(rig.now_s, (_face("f001", x_px, y_px),))  # the same capture as the image
        rig.step()
    first = rig.mode.shifts[0]
    assert first.decided_s < 0.1  # the face message about the image is in: no waiting
    assert first.label == "face f001"
    assert math.degrees(first.yaw_world_rad) == pytest.approx(-15.0, abs=1.5)


def test_without_faces_the_same_dim_patch_does_not_win():
    rig = Rig(FIVE_PLUS + [Item(-15.0, -5.0, 0.35, radius_deg=1.5)])
    rig.run(0.4)
    assert rig.mode.shifts and rig.mode.shifts[0].label.startswith("pixel")
    assert rig.scene.item_at(rig.mode.shifts[0].yaw_world_rad, rig.mode.shifts[0].pitch_rad) != len(FIVE_PLUS)


def test_face_boost_covers_the_box_not_a_pixel():
    rig = Rig([Item(0.0, -5.0, 0.4, radius_deg=3.0)])
    x_px, y_px = rig.scene.model.angles_to_pixel(0.0, math.radians(-5.0 + 11.46))
    rig.faces = FaceFrame(0.0, (_face("f001", x_px, y_px, width_px=20.0),))
    rig.step()                                          # the first image: the face is boosted, then attended
    final = rig.mode.last_map
    scale = final.shape[1] / IMAGE_SIZE_PX[0]
    boosted = final >= 1.0 - 1e-6
    assert boosted.sum() >= int((20 * scale) ** 2 * 0.8)  # the whole box, about 8 x 8 map pixels
    rows, cols = np.nonzero(boosted)
    assert (cols.max() - cols.min() + 1) == pytest.approx(20 * scale, abs=2)


def test_status_working_then_success_on_mutual_gaze_and_reset_on_entry():
    rig = Rig(FIVE_PLUS)
    rig.step()                                          # tick 1: scanning, nobody
    assert rig.statuses[-1] is ModeStatus.WORKING
    assert rig.controller.status is ModeStatus.WORKING
    # A far face with mutual gaze (3 m): not a visitor.
    rig.faces = FaceFrame(rig.now_s, (_face("f001", 80, 60, mutual=True, depth_m=3.0),))
    rig.step()
    assert rig.statuses[-1] is ModeStatus.WORKING
    # A near one (1.5 m): success from this very tick on.
    rig.faces = FaceFrame(rig.now_s, (_face("f002", 80, 60, mutual=True, depth_m=1.5),))
    rig.step()
    assert rig.statuses[-1] is ModeStatus.SUCCESS
    assert rig.mode.visitor_label == "f002"
    rig.faces = None
    rig.run(0.5)
    assert set(rig.statuses[-15:]) == {ModeStatus.SUCCESS}  # latched while the mode lasts
    assert rig.controller.set_mode("scanning").success  # entered again: reset
    assert rig.controller.status is ModeStatus.WORKING
    rig.step()
    assert rig.statuses[-1] is ModeStatus.WORKING


def test_mutual_gaze_without_depth_uses_the_box_size():
    rig = Rig(FIVE_PLUS)
    model = rig.scene.model
    far_box_px = model.fx_px * 0.16 / 4.0   # a face 4 m away
    near_box_px = model.fx_px * 0.16 / 1.0  # 1 m away
    rig.faces = FaceFrame(rig.now_s, (_face("far", 80, 60, width_px=far_box_px, mutual=True),))
    rig.step()
    assert rig.statuses[-1] is ModeStatus.WORKING
    rig.faces = FaceFrame(rig.now_s, (_face("near", 80, 60, width_px=near_box_px, mutual=True),))
    rig.step()
    assert rig.statuses[-1] is ModeStatus.SUCCESS


def test_stale_mutual_gaze_does_not_count():
    rig = Rig(FIVE_PLUS)
    rig.run(1.0)
    rig.faces = FaceFrame(rig.now_s - 2.0, (_face("old", 80, 60, mutual=True, depth_m=1.0),))
    rig.step()
    assert rig.statuses[-1] is ModeStatus.WORKING


def test_without_an_image_it_waits_and_says_so():
    rig = Rig(FIVE_PLUS)
    for _ in range(5):
        rig.step(image=False)                          # expect: working, waiting for the camera, no goal
        assert rig.statuses[-1] is ModeStatus.WORKING
        assert rig.mode.waiting_for == ("Camera",)
        assert rig.decisions[-1].head is None
    rig.step()                                         # an image arrives: no longer waiting for the camera
    assert rig.mode.waiting_for == ()
    assert rig.decisions[-1].head is None              # but for the face detector's word on it (0.25 s)
    rig.run(0.25)
    assert rig.decisions[-1].head is not None and len(rig.mode.shifts) == 1


def test_time_going_backwards_restarts_the_scan():
    rig = Rig(FIVE_PLUS)
    rig.run(2.0)
    assert len(rig.mode.memory) > 0
    mode = rig.mode
    mode.step(rig.controller.resolver.resolve(Percepts(joints=rig.joints), 0.5), 0.5)
    assert len(mode.memory) == 0 and len(mode.shifts) == 0


def test_motion_channel_is_silent_while_the_head_moves():
    rig = Rig(FIVE_PLUS)
    moving = []
    for _ in range(60):
        rig.step()
        joints = rig.joints
        moving.append((max(abs(joints.yaw_vel_rad_s), abs(joints.pitch_vel_rad_s)) > 0.05, rig.mode.last_head_moving))
    assert any(m for m, _ in moving)
    for head_moves, flagged in moving:
        if head_moves:
            assert flagged


def test_scan_config_reads_the_keys():
    settings = config(scanDwell=1.5, faceSaliencyBoost=2, saliencyModel="ittiKoch").scanning
    assert settings.dwell_s == 1.5 and settings.face_boost == 2.0 and settings.saliency_model == "ittiKoch"
    assert settings.yaw_range_rad[1] == pytest.approx(0.58353, abs=1e-6) and settings.yaw_range_rad[1] <= 0.58353
    assert settings.pitch_range_rad[0] == pytest.approx(-0.3, abs=1e-6) and settings.pitch_range_rad[0] >= -0.3


@pytest.mark.parametrize("key, value", [("scanYawRange", "10 -10"), ("scanYawRange", "5"),
                                        ("scanPitchRange", "-50 0"), ("habituationFrames", "0"),
                                        ("saliencyModel", "spectral")])
def test_bad_scanning_keys_are_reported(key, value):
    from overt_attention.settings.config import ConfigError

    with pytest.raises(ConfigError, match=key):
        config(**{key: value})


def test_images_are_analysed_for_each_choice_and_otherwise_at_most_every_analysis_period():
    from overt_attention.modes.scanning import ANALYSIS_PERIOD_S

    rig = Rig(FIVE_PLUS)
    analysed: List[float] = []
    for _ in range(int(round(6.0 * CAMERA_RATE_HZ))):
        rig.step()
        if rig.mode.analysed_s is not None and (not analysed or rig.mode.analysed_s > analysed[-1]):
            analysed.append(rig.mode.analysed_s)
    shifts = list(rig.mode.shifts)
    assert len(shifts) >= 5
    assert all(s.stamp_s in analysed for s in shifts)  # every shift was chosen from an analysed image
    # Within a dwell (no shift due; a shift back to a place seen earlier measures it on arrival,
    # which is analysed at once) consecutive analysed images are at least a period apart.
    dwell_s = rig.mode.settings.dwell_s
    inside = []
    for t in analysed:
        last = [s for s in shifts if s.decided_s < t]
        if last and t < last[-1].decided_s + dwell_s - 1e-6 and last[-1].label != "seen earlier":
            inside.append((last[-1].decided_s, t))
    gaps = [b[1] - a[1] for a, b in zip(inside, inside[1:]) if a[0] == b[0]]
    assert len(gaps) >= 10
    assert min(gaps) >= ANALYSIS_PERIOD_S - 1e-6
    assert len(analysed) < 0.6 * int(round(6.0 * CAMERA_RATE_HZ))  # far fewer than every image
