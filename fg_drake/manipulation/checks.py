"""Physical success checks, one per task, read from the simulation's ground truth while the primitive runs.

A check samples the plant every ``SAMPLE_PERIOD`` seconds (a Simulator monitor) and decides at the end:

- bean_pouring: at least half the beans end inside the bowl;
- bean_scooping: at least one bean ends above the pot's rim (by 2 cm) and within 4 cm of the spoon's bowl;
- nail_pounding: the nail is driven at least ``min_nail_depth`` (5 mm) into its block;
- knife_handover: the hand holds the knife by the blade only, and the handle points toward the receiver's hand
  within ``max_handover_angle_deg`` (30 deg) with the handle within 25 cm of it;
- bottle_opening: the cap turns at least ``min_cap_turn_deg`` (180 deg) on its joint;
- ingredients_mixing: the spoon's head stays inside the pot while it sweeps a full turn about the pot's axis;
- dish_washing, mug_cleaning: the tool's working part (bristles, scrub pad) slides at least
  ``min_sweep_length`` along the target in contact (path length of the contact point in the target's frame);
- ketchup_squeezing: for ``squeeze_seconds`` (80 % of it, summed) the nozzle points down within 30 deg over the
  plate, at most 25 cm above it, while the gripper squeezes with at least 90 % of ``squeeze_force``.
"""

from __future__ import annotations

import dataclasses as dc
from collections.abc import Callable

import numpy as np
from pydrake.math import RigidTransform
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import Context, EventStatus
from scipy.spatial import cKDTree

from fg_drake.manipulation.config import TASKS
from fg_drake.manipulation.scenes import PLATE_RADIUS, TaskScene

SAMPLE_PERIOD = 0.02  # s
WORKING_CONTACT_DISTANCE = 0.008  # m: a contact this close to the working part's surface is the working part's
MAX_CONTACT_JUMP = 0.03  # m between samples: a larger jump is a new contact, not a slide
SCOOP_RISE, SCOOP_NEAR = 0.02, 0.04
SQUEEZE_MAX_ANGLE_DEG, SQUEEZE_MAX_HEIGHT = 30.0, 0.25
HANDOVER_MAX_DISTANCE = 0.25


@dc.dataclass
class CheckResult:
    passed: bool
    reason: str
    details: dict = dc.field(default_factory=dict)


@dc.dataclass
class Probe:
    """Ground-truth readings of one simulated task scene."""

    plant: MultibodyPlant
    scene: TaskScene
    instances: dict[str, object]  # scene object name -> model instance
    grip_force: Callable[[Context], float] | None = None  # N, from the gripper driver (root context)

    def _body(self, name: str):
        obj = next(o for o in self.scene.scene_objects() if o.name == name)
        return self.plant.GetBodyByName(obj.body_name, self.instances[name])

    def X_W(self, context: Context, name: str) -> RigidTransform:
        return self.plant.EvalBodyPoseInWorld(self.plant.GetMyContextFromRoot(context), self._body(name))

    def bean_positions(self, context: Context) -> np.ndarray:
        return np.array([self.X_W(context, b.name).translation() for b in self.scene.beans]).reshape(-1, 3)

    def joint_position(self, context: Context, joint: str, instance: str) -> float:
        j = self.plant.GetJointByName(joint, self.instances[instance])
        return float(j.GetOnePosition(self.plant.GetMyContextFromRoot(context)))

    def contact_points(self, context: Context, name_a: str, name_b: str) -> list[np.ndarray]:
        """Contact points (W) between two scene objects' bodies, point pairs and hydroelastic centroids."""
        plant_context = self.plant.GetMyContextFromRoot(context)
        results = self.plant.get_contact_results_output_port().Eval(plant_context)
        wanted = {self._body(name_a).index(), self._body(name_b).index()}
        points = []
        for i in range(results.num_point_pair_contacts()):
            info = results.point_pair_contact_info(i)
            if {info.bodyA_index(), info.bodyB_index()} == wanted:
                points.append(np.asarray(info.contact_point()))
        if results.num_hydroelastic_contacts():
            inspector = self.plant.get_geometry_query_input_port().Eval(plant_context).inspector()
            for i in range(results.num_hydroelastic_contacts()):
                surface = results.hydroelastic_contact_info(i).contact_surface()
                bodies = {self.plant.GetBodyFromFrameId(inspector.GetFrameId(g)).index()
                          for g in (surface.id_M(), surface.id_N())}
                if bodies == wanted:
                    points.append(np.asarray(surface.centroid()))
        return points


class Check:
    """Samples a probe during execution; ``result`` decides."""

    def __init__(self, probe: Probe):
        self.probe = probe
        self.config = probe.scene.config

    def sample(self, context: Context) -> None:
        """Called every SAMPLE_PERIOD; most checks only need the end state."""

    def result(self, context: Context) -> CheckResult:
        raise NotImplementedError


def _in_container(scene: TaskScene, X_WR: RigidTransform, p_W: np.ndarray, margin: float = 0.01) -> np.ndarray:
    p_R = (X_WR.inverse().multiply(np.atleast_2d(p_W).T)).T
    c = scene.container
    radial = np.hypot(p_R[:, 0], p_R[:, 1])
    return (radial < c.inner_radius) & (p_R[:, 2] > -margin) & (p_R[:, 2] < c.floor + c.depth + margin)


class PourCheck(Check):
    def result(self, context):
        inside = _in_container(self.probe.scene, self.probe.X_W(context, "receptacle"), self.probe.bean_positions(context))
        n, k = len(inside), int(inside.sum())
        details = {"beans_in_bowl": k, "beans": n}
        return CheckResult(k >= n / 2, "" if k >= n / 2 else f"only {k} of {n} beans in the bowl", details)


class ScoopCheck(Check):
    def result(self, context):
        scene = self.probe.scene
        rim_z = self.probe.X_W(context, "receptacle").translation()[2] + scene.container.floor + scene.container.depth
        head_W = self.probe.X_W(context, "tool").multiply(_work_center(scene))
        beans = self.probe.bean_positions(context)
        lifted = (beans[:, 2] > rim_z + SCOOP_RISE) & (np.linalg.norm(beans - head_W, axis=1) < SCOOP_NEAR)
        k = int(lifted.sum())
        return CheckResult(k >= 1, "" if k else "no bean left the pot in the spoon", {"beans_scooped": k})


class PoundCheck(Check):
    def __init__(self, probe):
        super().__init__(probe)
        self.start: float | None = None

    def sample(self, context):
        if self.start is None:
            self.start = self.probe.joint_position(context, "nail_slide", "receptacle")

    def result(self, context):
        self.sample(context)
        depth = self.start - self.probe.joint_position(context, "nail_slide", "receptacle")
        ok = depth >= self.config.min_nail_depth
        return CheckResult(ok, "" if ok else f"nail driven only {1000 * depth:.1f} mm", {"nail_depth": depth})


class OpenCheck(Check):
    def __init__(self, probe):
        super().__init__(probe)
        self.start: float | None = None

    def sample(self, context):
        if self.start is None:
            self.start = self.probe.joint_position(context, "cap_turn", "tool")

    def result(self, context):
        self.sample(context)
        turn = float(abs(np.rad2deg(self.probe.joint_position(context, "cap_turn", "tool") - self.start)))
        ok = bool(turn >= self.config.min_cap_turn_deg)
        return CheckResult(ok, "" if ok else f"cap turned only {turn:.0f} deg", {"cap_turn_deg": turn})


class HandoverCheck(Check):
    def __init__(self, probe, held_parts: frozenset[str]):
        super().__init__(probe)
        self.held_parts = held_parts

    def result(self, context):
        scene = self.probe.scene
        use = TASKS[self.config.task].tools[self.config.tool]
        X_WO = self.probe.X_W(context, "tool")
        grip_W = X_WO.multiply(_centroid(scene, use.hold))
        handle_W = X_WO.multiply(_work_center(scene))
        hand_W = self.probe.X_W(context, "receptacle").multiply(scene.marker_R)
        u, v = handle_W - grip_W, hand_W - grip_W
        angle = float(np.rad2deg(np.arccos(np.clip(u @ v / (np.linalg.norm(u) * np.linalg.norm(v)), -1, 1))))
        distance = float(np.linalg.norm(hand_W - handle_W))
        details = {"handle_angle_deg": angle, "handle_to_hand": distance}
        if not self.held_parts or not self.held_parts <= set(use.hold):
            return CheckResult(False, f"held by {', '.join(sorted(self.held_parts)) or 'nothing'}, not the blade",
                               details)
        if angle > self.config.max_handover_angle_deg:
            return CheckResult(False, f"handle {angle:.0f} deg off the direction to the receiver", details)
        if distance > HANDOVER_MAX_DISTANCE:
            return CheckResult(False, f"handle {100 * distance:.0f} cm from the receiver's hand", details)
        return CheckResult(True, "", details)


class StirCheck(Check):
    def __init__(self, probe):
        super().__init__(probe)
        self.best = 0.0
        self.swept = 0.0
        self.last_angle: float | None = None

    def sample(self, context):
        scene = self.probe.scene
        X_WR = self.probe.X_W(context, "receptacle")
        head_W = self.probe.X_W(context, "tool").multiply(_work_center(scene))
        if not _in_container(scene, X_WR, head_W, margin=0.0)[0]:
            self.swept, self.last_angle = 0.0, None
            return
        p_R = X_WR.inverse().multiply(head_W)
        angle = float(np.arctan2(p_R[1], p_R[0]))
        if self.last_angle is not None:
            self.swept += float(np.angle(np.exp(1j * (angle - self.last_angle))))
        self.last_angle = angle
        self.best = max(self.best, abs(self.swept))

    def result(self, context):
        turns = self.best / (2 * np.pi)
        ok = bool(turns >= 1.0)
        return CheckResult(ok, "" if ok else f"the head stirred {turns:.2f} turns inside the pot", {"stir_turns": turns})


class SweepCheck(Check):
    def __init__(self, probe):
        super().__init__(probe)
        use = TASKS[self.config.task].tools[self.config.tool]
        self.work = cKDTree(probe.scene.part_points(use.work, 600))
        self.length = 0.0
        self.last_R: np.ndarray | None = None

    def sample(self, context):
        X_WO = self.probe.X_W(context, "tool")
        X_WR = self.probe.X_W(context, "receptacle")
        points = [p for p in self.probe.contact_points(context, "tool", "receptacle")
                  if self.work.query(X_WO.inverse().multiply(p))[0] < WORKING_CONTACT_DISTANCE]
        if not points:
            self.last_R = None
            return
        p_R = X_WR.inverse().multiply(np.mean(points, axis=0))
        if self.last_R is not None and np.linalg.norm(p_R - self.last_R) < MAX_CONTACT_JUMP:
            self.length += float(np.linalg.norm(p_R - self.last_R))
        self.last_R = p_R

    def result(self, context):
        ok = self.length >= self.config.min_sweep_length
        reason = "" if ok else f"working part swept {100 * self.length:.1f} cm in contact"
        return CheckResult(ok, reason, {"sweep_length": self.length})


class SqueezeCheck(Check):
    def __init__(self, probe):
        super().__init__(probe)
        self.seconds = 0.0
        self.best_angle = 180.0

    def sample(self, context):
        scene = self.probe.scene
        X_WO = self.probe.X_W(context, "tool")
        use = TASKS[self.config.task].tools[self.config.tool]
        tip_W = X_WO.multiply(_work_center(scene))
        axis = tip_W - X_WO.multiply(_centroid(scene, use.hold))
        angle = float(np.rad2deg(np.arccos(np.clip(-axis[2] / np.linalg.norm(axis), -1, 1))))
        self.best_angle = min(self.best_angle, angle)
        p_R = self.probe.X_W(context, "receptacle").inverse().multiply(tip_W)
        over = np.hypot(p_R[0], p_R[1]) < PLATE_RADIUS and 0 < p_R[2] < SQUEEZE_MAX_HEIGHT
        force = self.probe.grip_force(context) if self.probe.grip_force else 0.0
        if angle <= SQUEEZE_MAX_ANGLE_DEG and over and force >= 0.9 * self.config.squeeze_force:
            self.seconds += SAMPLE_PERIOD

    def result(self, context):
        ok = self.seconds >= 0.8 * self.config.squeeze_seconds
        details = {"squeeze_seconds": self.seconds, "best_nozzle_angle_deg": self.best_angle}
        reason = "" if ok else f"nozzle down over the plate while squeezing for only {self.seconds:.2f} s"
        return CheckResult(ok, reason, details)


def _centroid(scene: TaskScene, parts: tuple[str, ...]) -> np.ndarray:
    return np.mean([scene.tool_object.parts[p].centroid for p in parts], axis=0)


def _work_center(scene: TaskScene) -> np.ndarray:
    """The working part's centre in O (spoon bowl, hammer head, knife handle, nozzle ...)."""
    return _centroid(scene, TASKS[scene.config.task].tools[scene.config.tool].work)


_CHECKS = {
    "bean_pouring": PourCheck, "bean_scooping": ScoopCheck, "nail_pounding": PoundCheck,
    "bottle_opening": OpenCheck, "ingredients_mixing": StirCheck, "dish_washing": SweepCheck,
    "mug_cleaning": SweepCheck, "ketchup_squeezing": SqueezeCheck,
}


def make_check(probe: Probe, held_parts: frozenset[str] = frozenset()) -> Check:
    """The task's check; ``held_parts`` are the tool parts the grasp touches (the handover needs them)."""
    task = probe.scene.config.task
    if task == "knife_handover":
        return HandoverCheck(probe, held_parts)
    return _CHECKS[task](probe)


def monitor_with(simulator: Simulator, check: Check) -> None:
    """Sample ``check`` every SAMPLE_PERIOD of simulated time while the simulator advances."""
    next_time = [simulator.get_context().get_time()]

    def monitor(context: Context) -> EventStatus:
        if context.get_time() >= next_time[0]:
            check.sample(context)
            next_time[0] = context.get_time() + SAMPLE_PERIOD
        return EventStatus.Succeeded()

    simulator.set_monitor(monitor)
