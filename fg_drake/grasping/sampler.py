"""Task-agnostic 6-DoF antipodal grasp sampler (TAG) for the Robotiq 2F-85 on a single-view cloud.

Steps (all batched in numpy):
1. Seeds: rounds of ``num_seeds`` new random points of the target segment (voxel-downsampled), until
   ``target_candidates`` are collision-free or ``max_rounds`` ran. The closing axis a (+x_G) is the
   seed's inward normal tilted by a random angle up to ``axis_jitter_deg``.
2. Opposite contact along a, by the first rule that applies:
   - seen: the nearest segment point within ``contact_radius`` of the ray whose outward normal lies inside
     the friction cone about a (a back surface seen on a round object near its silhouette);
   - inferred: otherwise the far side is unseen. Objects rest on the table and the camera looks down, so
     the segment is read as a height map: the column under each seen point is solid down to the table.
     Among the segment points within ``extent_radius`` of the vertical plane through the ray, the ray
     is inside the column of a point q where its horizontal offset reaches q's, if q is not below the
     ray there; the contact distance is the largest such ray parameter (the object's visible extent
     along the axis), and the far surface is taken as the column's vertical wall, so its normal is the
     horizontal part of a: the axis must tilt less than the friction cone from the horizontal, and that
     contact's quality is discounted by ``inferred_discount``.
   The contact distance d must satisfy ``min_contact_distance`` <= d <= MAX_OPENING - ``width_margin``;
   the opening is d + ``width_margin`` (seen) or min(MAX_OPENING, d + ``far_margin``) (inferred: the
   unseen back may lie further out than the visible extent, by ~0.3 r on a cylinder lying down).
   Step 2 takes only seeds whose normal is more than ``edge_normal_deg`` from +z_W: an up-facing seed's
   inward normal points into the table, so it seeds an edge pinch instead (2b).
2b. Edge pinch (low objects lying flat: knives, spoons, spatulas): the closing axis is horizontal, across
   the narrow horizontal direction of the segment within ``edge_radius`` of the seed (the minor axis of
   that neighbourhood's horizontal spread, turned by up to ``axis_jitter_deg``). Read as a height map, the
   slab ``extent_radius`` either side of the axis line holds columns solid down to the table; both walls
   are inferred, at the slab's outermost columns on either side of the seed. Each wall's normal is taken
   horizontal, turned from the axis as the slab's outline there says (``_wall_angle``: the outermost
   points of the slab's two outer quarters), and must lie inside the friction cone; the opening is as for
   an inferred contact.
3. Approach: ``num_approaches`` directions z_G perpendicular to a over the half circle that points down
   (from below the horizontal the palm would be in the table): the most downward one, and the others
   evenly spread with a random offset per contact pair. An edge pinch approaches straight down.
4. Pad depth: G is first at the contacts' midpoint; it then slides along z_G to put the pads over the
   segment points seen between them, no lower than the table clearance allows, and by at most half a
   pad less ``pad_edge_margin`` (the contacts stay on the pads). Last it moves along x_G so that the near
   pad keeps ``width_margin`` / 2 from the seen seed and the rest of the opening lies beyond the far
   contact (all of ``far_margin`` less that, for an inferred one).
4b. Edge pinch depth: the pads' upper ends ``pad_edge_margin`` above the highest point between the walls,
   raised until every hand box is ``table_clearance`` above the table; the walls must still reach
   ``pad_edge_margin`` up the pads (partial pad overlap: on a 1.5 cm knife handle the pads' lower 10 mm
   touch). The contacts are the walls at the middle of that band.
4c. Rim pinch (``rim_pinch``; containers wider than the stroke: cups, mugs, pots): at a seed that is a local
   top (the highest point within 2 ``rim_gap`` of it, up to half ``rim_band``) whose edge-pinch slab is wider
   than the stroke, or a local top with a sideways normal whose slab is at most ``rim_max_width`` wide (a thin
   plate standing on its edge: a knife in a rack, a handle loop standing up), the seed may sit on a thin
   wall's top edge (its normal, averaged down both faces, often
   points sideways; such seeds make rim pinches only). The closing axis is the narrow direction of the points
   within ``rim_band`` of the seed's height, not jittered (``rim_jitter_deg``: a curved wall turned off the
   radial direction touches the inner pad at one edge only). The wall is the run of those points along the
   axis that reaches the seed with no two empty ``rim_gap`` bins in a row, ``rim_min_width`` to
   ``rim_max_width`` wide (wider is the top of a round body lying down); its ends are the walls, as in 2b.
   The pads straddle it straight down as in 4b, and again raised by each of ``rim_lifts``. Instead of 5b,
   the wall between the pads must stand within the friction cone of vertical (a flared bowl's does not).
5. Reject hands that hit the table or the scene cloud (fg_drake.grasping.collision).
5b. Pad contacts (``pad_contact_check``; not for edge pinches; rim pinches get 4c's check instead): the
   closing pads first touch the seen points between them nearest each pad (a patch 2 mm deep). The near
   patch's mean normal must face the near pad inside the friction cone, and the line between the two
   patches' centres must lie inside the cone about x_G; otherwise a curved or slanted wall (a bowl's rim, a
   mug's side) turns the pinch off its axis.
6. Score in [0, 1] (``score`` below), keep the best ``max_candidates``, and ``sample`` returns a
   farthest-point subset of ``num_grasps`` (N_g) on grasp centre + scaled approach, best candidate first.
7. Fallback (``fallback``): when steps 1-6 find nothing, they run again with rim pinches on (a cup, bowl or
   pitcher wider than the stroke has no antipodal pair and no edge to pinch), and if that finds nothing too,
   with rim pinches and without the pad-contact check, and last with the hand allowed down to
   ``low_clearance`` above the table and the contacts that close to the pads' ends (a 3-5 mm wire hanger
   lying flat reaches only the pads' lowest millimetres). An object that has candidates keeps exactly them.
"""

from collections.abc import Iterator
from dataclasses import dataclass, field, fields, replace

import fpsample
import numpy as np
import open3d as o3d
from scipy.spatial import cKDTree

from fg_drake.errors import FgDrakeError
from fg_drake.grasping import gripper
from fg_drake.grasping.candidates import GraspCandidate
from fg_drake.grasping.collision import SceneCollision, approach_is_clear, hand_reach, lowest_z

_UP = np.array([0.0, 0.0, 1.0])
_RAISE_SLACK = 1e-6  # m a raised hand stays above the clearance, so rounding does not put it on the line


@dataclass
class SamplerConfig:
    """Sampler parameters (SI units; angles in degrees where the name says so)."""

    num_seeds: int = 75  # seed points per round
    target_candidates: int = 100  # further rounds of new seeds run until this many are collision-free
    max_rounds: int = 8  # at most this many rounds
    num_approaches: int = 8  # approach directions per contact pair, over the downward half circle
    axis_jitter_deg: float = 10.0  # max tilt of the closing axis from the seed's inward normal
    edge_normal_deg: float = 45.0  # seeds whose normal is this close to +z_W seed edge pinches instead
    edge_radius: float = 0.02  # m, neighbourhood whose horizontal spread gives an edge pinch's closing axis
    friction: float = 0.5  # Coulomb mu; friction cone half-angle atan(mu) = 26.6 deg
    width_margin: float = 0.010  # opening beyond a seen contact distance (5 mm clearance per pad)
    inferred_margin: float = 0.020  # opening beyond an edge pinch's inferred walls
    # Opening beyond an inferred far contact, all of it on the far side (the near pad keeps width_margin / 2
    # from the seen seed): the hidden back of a round object lies beyond its visible extent, ~0.3 r for a
    # cylinder lying down, up to r for an upright one seen along the axis. 0.04 gave the most stable top-1
    # in bench_sampler_stability.py (0.02 / 0.03 / 0.04: 0.65 / 0.70 / 0.70, all candidates 0.52 / 0.59 /
    # 0.59); requiring it to fit in the stroke instead of capping the opening left 3 of 40 objects without
    # candidates.
    far_margin: float = 0.040
    min_contact_distance: float = 0.005  # thinner pairs are noise, not objects
    contact_radius: float = 0.003  # radius about the axis ray in which a seen opposite point counts
    extent_radius: float = 0.011  # half-width of the slab for the inferred extent (half a pad width)
    inferred_discount: float = 0.7  # factor on an inferred far contact's quality (the wall is assumed)
    pad_edge_margin: float = 0.004  # contacts stay this far inside the pad's ends when G slides
    table_clearance: float = 0.005  # the hand stays this far above the table
    collision_voxel: float = 0.0  # voxel size of the scene cloud for the collision test (0: every point)
    segment_voxel: float = 0.003  # segment voxel size; <= contact_radius, so a ray through it meets a point
    max_segment_points: int = 2500  # larger segments (after the voxel grid) are randomly subsampled
    # Where the open pads will first touch (step 5b): the seen patch nearest the near pad must face it inside
    # the friction cone, and the line to the patch nearest the far pad must lie inside the cone about the
    # closing axis (curved and slanted walls: bowl rims, mug walls). Not for edge pinches.
    pad_contact_check: bool = True
    rim_pinch: bool = False  # step 4c (opt-in): pinch a wall top where the edge pinch is wider than the stroke
    rim_band: float = 0.004  # m, the wall's points lie this close to the seed's height
    rim_gap: float = 0.003  # m, bin of the wall's run; two empty bins in a row end it
    rim_max_width: float = 0.015  # m, a wider run is the top of a round body lying down, not a wall
    rim_min_width: float = 0.002  # m, a 3-5 mm wall's top spans only one or two voxels of the segment
    # A curved wall turned off the radial direction meets the inner pad at one of its edges only, off the
    # outer contact; the ground-truth close then finds the contacts' line outside the friction cone.
    rim_jitter_deg: float = 0.0
    rim_lifts: list[float] = field(default_factory=lambda: [0.01, 0.02])  # m, raised pads also tried (4c)
    fallback: bool = False  # step 7: on an empty result, retry with rim pinches, then also without 5b, then low
    # Step 7's last try: table_clearance and pad_edge_margin at most this (0: no such try). At 3 mm the
    # pads held 7 mm scissors by 2 mm and did not lift them (docs/results.md, "Sampler fallback"); at 1.5 mm
    # two flat wire hangers were lifted ("Thin objects lying flat").
    low_clearance: float = 0.0015
    approach_checks: list[float] = field(default_factory=lambda: [0.03, 0.06, 0.10])  # m back along -z_G the open hand must be clear
    num_grasps: int = 25  # N_g, the farthest-point subset ``sample`` returns
    max_candidates: int = 1000  # best-scoring collision-free candidates kept before FPS
    fps_approach_scale: float = 0.05  # m, weight of the approach direction in the FPS distance
    weight_antipodal: float = 0.6  # score weights (sum to 1)
    weight_centring: float = 0.3
    weight_top: float = 0.1

    def __post_init__(self) -> None:
        self.check()

    def check(self) -> None:
        """Raise FgDrakeError naming the first bad value (pydrake's yaml sets fields after __post_init__, so a
        loaded config is checked again by the scenario)."""
        weights = self.weight_antipodal + self.weight_centring + self.weight_top
        if not np.isclose(weights, 1.0):
            raise FgDrakeError(f"sampler score weights must sum to 1, got {weights}")
        if min(self.num_seeds, self.num_approaches, self.num_grasps, self.max_rounds) < 1:
            raise FgDrakeError("sampler num_seeds, num_approaches, num_grasps and max_rounds must be >= 1")
        if not 0.0 <= self.edge_normal_deg <= 90.0:
            raise FgDrakeError(f"sampler edge_normal_deg must lie in [0, 90], got {self.edge_normal_deg}")
        most = gripper.PAD_LENGTH - 2 * self.pad_edge_margin
        if any(not 0.0 < lift <= most for lift in self.rim_lifts):
            raise FgDrakeError(f"sampler rim_lifts must each lie in (0, {most:.4f}] m, got {self.rim_lifts}")
        if self.edge_radius <= 0.0:
            raise FgDrakeError(f"sampler edge_radius must be > 0, got {self.edge_radius}")
        if self.low_clearance < 0.0:
            raise FgDrakeError(f"sampler low_clearance must be >= 0, got {self.low_clearance}")

    def relaxed(self) -> Iterator["SamplerConfig"]:
        """The fallback configurations of step 7, in order, that differ from this one."""
        if not self.fallback:
            return
        tried = replace(self, fallback=False)
        rims = replace(tried, rim_pinch=True)
        unchecked = replace(rims, pad_contact_check=False)
        steps = [rims, unchecked]
        if self.low_clearance > 0.0:
            steps.append(replace(unchecked, table_clearance=min(self.table_clearance, self.low_clearance),
                                 pad_edge_margin=min(self.pad_edge_margin, self.low_clearance)))
        for relaxed in steps:
            if relaxed != tried:
                yield relaxed
                tried = relaxed

    @property
    def cone(self) -> float:
        """Friction cone half-angle (rad)."""
        return float(np.arctan(self.friction))


@dataclass
class _Pairs:
    """Contact pairs that passed the width and friction tests (P of them)."""

    seed: np.ndarray  # (P, 3) seen contact
    axis: np.ndarray  # (P, 3) closing axis, seed -> far contact
    distance: np.ndarray  # (P,)
    opening: np.ndarray  # (P,)
    quality: np.ndarray  # (P,) product of the two contacts' friction-cone qualities
    inferred: np.ndarray  # (P,) bool
    edge: np.ndarray  # (P,) bool: an edge pinch (both walls inferred; ``seed`` is then the near wall)
    rim: np.ndarray  # (P,) bool: an edge pinch on a container's wall top (step 4c)

    @staticmethod
    def joined(first: "_Pairs", second: "_Pairs") -> "_Pairs":
        """Both sets of pairs, first then second."""
        return _Pairs(
            **{
                f.name: np.concatenate([getattr(first, f.name), getattr(second, f.name)])
                for f in fields(_Pairs)
            }
        )


@dataclass
class _Found:
    """Collision-free candidates as arrays (K of them)."""

    X_WG: np.ndarray  # (K, 4, 4)
    width: np.ndarray  # (K,)
    score: np.ndarray  # (K,)
    contacts: np.ndarray  # (K, 2, 3)
    inferred: np.ndarray  # (K,) bool
    edge: np.ndarray  # (K,) bool


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def _perpendicular(a: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """Random unit vectors perpendicular to the unit rows of ``a``."""
    r = rng.standard_normal(a.shape)
    r -= np.sum(r * a, axis=1, keepdims=True) * a
    return _unit(r)


class AntipodalSampler:
    """Antipodal grasps on one segment of a single-view cloud, collision-checked against the whole scene."""

    def __init__(self, config: SamplerConfig | None = None):
        self.config = config or SamplerConfig()

    def sample(
        self,
        segment_points: np.ndarray,
        segment_normals: np.ndarray,
        scene_points: np.ndarray,
        table_z: float,
        rng: np.random.Generator,
    ) -> list[GraspCandidate]:
        """Up to N_g collision-free candidates spread by FPS, sorted by score (an empty list when none)."""
        candidates = self.sample_all(segment_points, segment_normals, scene_points, table_z, rng)
        return farthest_subset(candidates, self.config.num_grasps, self.config.fps_approach_scale)

    def sample_all(
        self,
        segment_points: np.ndarray,
        segment_normals: np.ndarray,
        scene_points: np.ndarray,
        table_z: float,
        rng: np.random.Generator,
    ) -> list[GraspCandidate]:
        """Every collision-free candidate (at most ``max_candidates``, the best), sorted by score; on an
        empty result, those of the first fallback configuration (step 7) that finds any."""
        candidates = self._candidates(segment_points, segment_normals, scene_points, table_z, rng)
        for relaxed in self.config.relaxed():
            if candidates:
                break
            candidates = AntipodalSampler(relaxed)._candidates(segment_points, segment_normals, scene_points,
                                                               table_z, rng)
        return candidates

    def _candidates(self, segment_points: np.ndarray, segment_normals: np.ndarray, scene_points: np.ndarray,
                    table_z: float, rng: np.random.Generator) -> list[GraspCandidate]:
        """Steps 1 to 6 under this sampler's configuration."""
        cfg = self.config
        points, normals = _downsampled(*_checked_segment(segment_points, segment_normals), cfg.segment_voxel)
        if len(points) > cfg.max_segment_points:
            keep = np.sort(rng.choice(len(points), cfg.max_segment_points, replace=False))
            points, normals = points[keep], normals[keep]
        # G stays within half the stroke plus half a pad of the segment, the hand within its reach of G.
        margin = hand_reach() + gripper.MAX_OPENING / 2 + gripper.PAD_LENGTH / 2
        region = np.stack([points.min(axis=0) - margin, points.max(axis=0) + margin]) if len(points) else None
        collision = SceneCollision(scene_points, table_z, cfg.table_clearance, cfg.collision_voxel, region)
        seed_order = rng.permutation(len(points))[: cfg.num_seeds * cfg.max_rounds]
        rounds: list[_Found] = []
        for start in range(0, len(seed_order), cfg.num_seeds):
            if sum(len(found.score) for found in rounds) >= cfg.target_candidates:
                break
            rounds.append(
                self._round(points, normals, seed_order[start : start + cfg.num_seeds], collision, rng)
            )
        if not rounds:
            return []
        found = _Found(
            **{f.name: np.concatenate([getattr(r, f.name) for r in rounds]) for f in fields(_Found)}
        )
        order = np.argsort(-found.score, kind="stable")[: cfg.max_candidates]
        return [
            GraspCandidate(
                X_WG=found.X_WG[i],
                width=float(found.width[i]),
                score=float(found.score[i]),
                contacts=found.contacts[i],
                inferred=bool(found.inferred[i]),
                edge=bool(found.edge[i]),
            )
            for i in order
        ]

    def _round(
        self,
        points: np.ndarray,
        normals: np.ndarray,
        seed_ids: np.ndarray,
        collision: SceneCollision,
        rng: np.random.Generator,
    ) -> _Found:
        """The collision-free, scored candidates from one batch of seeds (steps 2 to 6, before the cap)."""
        up_facing = normals[seed_ids, 2] >= np.cos(np.radians(self.config.edge_normal_deg))
        normal_pairs = self._contact_pairs(points, normals, seed_ids[~up_facing], rng)
        X_normal, normal_ids = self._poses(points, normal_pairs, collision.table_z, rng)
        # Rim pinches start at local tops; a wall's top edge often has a sideways normal (its neighbourhood runs
        # down both faces), so such seeds make rim pinches only.
        tops = np.zeros(len(seed_ids), bool)
        if self.config.rim_pinch:
            tops = _local_tops(points, seed_ids, 2 * self.config.rim_gap, self.config.rim_band / 2)
        pinch = up_facing | tops
        edge_pairs, X_edge = self._edge_pinches(
            points, seed_ids[pinch], tops[pinch], ~up_facing[pinch], collision.table_z, rng
        )
        pairs = _Pairs.joined(normal_pairs, edge_pairs)
        X_WG = np.concatenate([X_normal, X_edge])
        pair_ids = np.concatenate([normal_ids, len(normal_pairs.seed) + np.arange(len(edge_pairs.seed))])
        free = ~collision.collisions(X_WG, pairs.opening[pair_ids])
        X_WG, pair_ids = X_WG[free], pair_ids[free]
        clear = approach_is_clear(collision, X_WG, pairs.opening[pair_ids], self.config.approach_checks)
        X_WG, pair_ids = X_WG[clear], pair_ids[clear]
        if self.config.pad_contact_check:
            normal, rim, opening = ~pairs.edge[pair_ids], pairs.rim[pair_ids], pairs.opening[pair_ids]
            touch = ~normal  # edge pinches pass; rim pinches are edge pinches with a check of their own
            touch[normal] = _pad_contacts_ok(points, normals, X_WG[normal], opening[normal], self.config.cone)
            touch[rim] = _wall_upright(points, X_WG[rim], opening[rim], self.config.cone)
            X_WG, pair_ids = X_WG[touch], pair_ids[touch]
        far = pairs.seed + pairs.distance[:, None] * pairs.axis
        return _Found(
            X_WG=X_WG,
            width=pairs.opening[pair_ids],
            score=self.score(X_WG, pairs.quality[pair_ids], points),
            contacts=np.stack([pairs.seed, far], axis=1)[pair_ids],
            inferred=pairs.inferred[pair_ids],
            edge=pairs.edge[pair_ids],
        )

    def _contact_pairs(
        self, points: np.ndarray, normals: np.ndarray, seed_ids: np.ndarray, rng: np.random.Generator
    ) -> _Pairs:
        """Jittered closing axes at the seeds and their opposite contacts (step 2 of the module doc)."""
        cfg = self.config
        seed, inward = points[seed_ids], -normals[seed_ids]
        jitter = np.radians(cfg.axis_jitter_deg) * rng.uniform(0.0, 1.0, len(seed))
        axis = _unit(np.cos(jitter)[:, None] * inward + np.sin(jitter)[:, None] * _perpendicular(inward, rng))

        offsets = points[None, :, :] - seed[:, None, :]  # (S, M, 3)
        t = np.einsum("smj,sj->sm", offsets, axis)
        perp_sq = np.einsum("smj,smj->sm", offsets, offsets) - t**2
        cos_far = axis @ normals.T  # (S, M): far outward normal . axis
        cos_cone = np.cos(cfg.cone)
        seen_ok = (perp_sq <= cfg.contact_radius**2) & (t >= cfg.min_contact_distance) & (cos_far >= cos_cone)
        seen_along = np.where(seen_ok, t, np.inf)
        far_id = seen_along.argmin(axis=1)
        seen_t = seen_along[np.arange(len(seed)), far_id]

        # Height-map inference: the column under a seen point q is solid, the ray is inside it where its
        # horizontal offset reaches q's (parameter t_h) while q is not below it; the exit wall is vertical.
        horizontal = axis * [1.0, 1.0, 0.0]
        horizontal_sq = np.sum(horizontal**2, axis=1)
        tilt = np.arccos(np.clip(np.sqrt(horizontal_sq), 0.0, 1.0))  # of the axis from the horizontal plane
        t_h = np.einsum("smj,sj->sm", offsets, horizontal) / np.maximum(horizontal_sq, 1e-12)[:, None]
        lateral = np.cross(axis, _UP)
        # A vertical axis has no lateral direction (zero here); its tilt rejects it below.
        lateral /= np.maximum(np.linalg.norm(lateral, axis=1), 1e-12)[:, None]
        in_slab = np.abs(np.einsum("smj,sj->sm", offsets, lateral)) <= cfg.extent_radius
        not_below = offsets[:, :, 2] - t_h * axis[:, 2:3] >= -cfg.contact_radius
        inferred_t = np.where(in_slab & not_below, t_h, -np.inf).max(axis=1)

        seen = np.isfinite(seen_t)
        distance = np.where(seen, seen_t, inferred_t)
        margin = np.where(seen, cfg.width_margin, cfg.far_margin)
        seed_quality = 1.0 - np.arccos(np.clip(np.sum(inward * axis, axis=1), -1, 1)) / cfg.cone
        far_cos = np.clip(cos_far[np.arange(len(seed)), far_id], -1, 1)
        far_quality = np.where(
            seen, 1.0 - np.arccos(far_cos) / cfg.cone, cfg.inferred_discount * (1.0 - tilt / cfg.cone)
        )
        ok = (
            (distance >= cfg.min_contact_distance)
            & (distance <= gripper.MAX_OPENING - cfg.width_margin)
            & (seed_quality >= 0)
            & (far_quality >= 0)
        )
        opening = np.minimum(gripper.MAX_OPENING, distance + margin)
        count = int(ok.sum())
        return _Pairs(
            seed[ok],
            axis[ok],
            distance[ok],
            opening[ok],
            (seed_quality * far_quality)[ok],
            ~seen[ok],
            edge=np.zeros(count, bool),
            rim=np.zeros(count, bool),
        )

    def _edge_pinches(
        self,
        points: np.ndarray,
        seed_ids: np.ndarray,
        tops: np.ndarray,
        rim_only: np.ndarray,
        table_z: float,
        rng: np.random.Generator,
    ) -> tuple[_Pairs, np.ndarray]:
        """Edge pinches at the seeds, rim pinches at those of them that are local ``tops`` (and only rim
        pinches where ``rim_only``), and their top-down poses X_WG (P, 4, 4), one per pair (steps 2b, 4b
        and 4c of the module doc)."""
        cfg = self.config
        seed = points[seed_ids]
        S = len(seed)
        axis = self._narrow_axes(points, seed, np.inf, cfg.axis_jitter_deg, rng)
        # The columns under the points in the pad-wide slab along the axis are solid down to the table, so the
        # walls are the slab's outermost columns on either side of the seed (the seed's own is in the slab).
        offsets = points[None, :, :] - seed[:, None, :]  # (S, M, 3)
        t, across = _along_and_across(offsets, axis)
        in_slab = np.abs(across) <= cfg.extent_radius
        span = np.where(in_slab, t, -np.inf).max(axis=1) - np.where(in_slab, t, np.inf).min(axis=1)
        rim = tops & ((span > gripper.MAX_OPENING - cfg.width_margin) | (rim_only & (span <= cfg.rim_max_width)))
        if rim.any():  # across the wall at the seed's height: the band's own narrow direction
            level = np.abs(offsets[rim, :, 2]) <= cfg.rim_band
            axis[rim] = self._narrow_axes(points, seed[rim], cfg.rim_band, cfg.rim_jitter_deg, rng)
            t[rim], across[rim] = _along_and_across(offsets[rim], axis[rim])
            in_slab[rim] = _rim_run(t[rim], level & (np.abs(across[rim]) <= cfg.extent_radius), cfg.rim_gap)
        near = np.where(in_slab, t, np.inf).min(axis=1)
        distance = np.where(in_slab, t, -np.inf).max(axis=1) - near
        top = np.where(in_slab, points[None, :, 2], -np.inf).max(axis=1)
        # Each wall's normal is horizontal, turned from the axis as the slab's outline there says.
        wall_quality = [
            cfg.inferred_discount
            * (1.0 - _wall_angle(sign * t, across, in_slab, cfg.extent_radius) / cfg.cone)
            for sign in (-1, 1)
        ]
        opening = np.minimum(gripper.MAX_OPENING, distance + cfg.inferred_margin)

        # Straight down, the pads' upper ends pad_edge_margin above the top, raised where the table demands.
        half_pad = gripper.PAD_LENGTH / 2
        X_WG = np.tile(np.eye(4), (S, 1, 1))
        X_WG[:, :3, 0] = axis
        X_WG[:, :3, 1] = np.cross(-_UP, axis)
        X_WG[:, :3, 2] = -_UP
        X_WG[:, :2, 3] = seed[:, :2] + (near + distance / 2)[:, None] * axis[:, :2]
        X_WG[:, 2, 3] = top - half_pad + cfg.pad_edge_margin
        room = lowest_z(X_WG, opening) - (table_z + cfg.table_clearance)
        X_WG[:, 2, 3] -= np.minimum(room - _RAISE_SLACK, 0.0)
        pad_bottom = X_WG[:, 2, 3] - half_pad
        ok = (
            (distance >= np.where(rim, cfg.rim_min_width, cfg.min_contact_distance))
            & (distance <= gripper.MAX_OPENING - cfg.width_margin)
            & (top - pad_bottom >= cfg.pad_edge_margin)  # the walls reach that far up the pads
            & (wall_quality[0] >= 0)
            & (wall_quality[1] >= 0)
            & (rim | ~rim_only)
            & (~rim | (distance <= cfg.rim_max_width))
        )
        # A rim pinch is also tried with the pads raised by each of ``rim_lifts`` (where something stands close
        # beside the wall, the whole pad may not fit below its top); the less pad on the wall, the lower the quality.
        rims = np.flatnonzero(ok & rim)
        rows = np.concatenate([np.flatnonzero(ok)] + [rims] * len(cfg.rim_lifts))
        lift = np.concatenate([np.zeros(int(ok.sum()))] + [np.full(len(rims), h) for h in cfg.rim_lifts])
        X_WG = X_WG[rows]
        X_WG[:, 2, 3] += lift
        pad_bottom = X_WG[:, 2, 3] - half_pad
        # The contacts: each wall at the middle of the band the pads cover.
        near_wall = seed[rows] + near[rows, None] * axis[rows]
        near_wall[:, 2] = (top[rows] + np.maximum(pad_bottom, table_z)) / 2
        covered = 1.0 - lift / (gripper.PAD_LENGTH - cfg.pad_edge_margin)
        count = len(rows)
        pairs = _Pairs(
            near_wall,
            axis[rows],
            distance[rows],
            opening[rows],
            (wall_quality[0] * wall_quality[1])[rows] * covered,
            inferred=np.ones(count, bool),
            edge=np.ones(count, bool),
            rim=rim[rows],
        )
        return pairs, X_WG

    def _narrow_axes(
        self, points: np.ndarray, seed: np.ndarray, band: float, jitter_deg: float, rng: np.random.Generator
    ) -> np.ndarray:
        """(S, 3) horizontal closing axes: the minor axis of the horizontal spread of the points within
        ``edge_radius`` of each seed horizontally and ``band`` of its height, turned by up to ``jitter_deg``."""
        cfg = self.config
        neighbours = cKDTree(points[:, :2]).query_ball_point(seed[:, :2], cfg.edge_radius, return_sorted=False)
        spread = []
        for s, nb in zip(seed, neighbours):
            near = points[nb][np.abs(points[nb, 2] - s[2]) <= band]
            spread.append(np.cov(near[:, :2].T) if len(near) > 2 else np.eye(2))
        minor = np.linalg.eigh(np.array(spread).reshape(len(seed), 2, 2))[1][:, :, 0]  # eigenvalues ascending
        jitter = np.radians(jitter_deg) * rng.uniform(-1.0, 1.0, len(seed))
        cos, sin = np.cos(jitter), np.sin(jitter)
        axis = np.zeros((len(seed), 3))
        axis[:, 0] = cos * minor[:, 0] - sin * minor[:, 1]
        axis[:, 1] = sin * minor[:, 0] + cos * minor[:, 1]
        return axis

    def _poses(
        self, points: np.ndarray, pairs: _Pairs, table_z: float, rng: np.random.Generator
    ) -> tuple[np.ndarray, np.ndarray]:
        """X_WG (K, 4, 4) for every pair and approach, and each pose's pair index (steps 3 and 4)."""
        cfg = self.config
        P, n = len(pairs.seed), cfg.num_approaches
        if P == 0:
            return np.zeros((0, 4, 4)), np.zeros(0, dtype=np.int64)
        x = pairs.axis
        down = -_UP - (x @ -_UP)[:, None] * x
        sideways = np.cross(x, [1.0, 0.0, 0.0])
        sideways = np.where(
            np.linalg.norm(sideways, axis=1, keepdims=True) < 1e-6, np.cross(x, [0.0, 1.0, 0.0]), sideways
        )
        u = np.where(np.linalg.norm(down, axis=1, keepdims=True) < 1e-6, sideways, down)
        u = _unit(u)
        v = np.cross(x, u)
        # Angle from the most downward approach u: u itself (best for low objects on the table), the
        # others spread evenly over the half circle with a random offset per pair.
        steps = np.arange(n)[None, :] + (np.arange(n)[None, :] > 0) * rng.uniform(0.0, 1.0, (P, 1))
        phi = np.mod(np.pi * steps / n + np.pi / 2, np.pi) - np.pi / 2  # (P, n), in [-pi/2, pi/2)
        z = np.cos(phi)[..., None] * u[:, None, :] + np.sin(phi)[..., None] * v[:, None, :]  # (P, n, 3)
        y = np.cross(z, x[:, None, :])
        center = pairs.seed + 0.5 * pairs.distance[:, None] * x
        X_WG = np.zeros((P, n, 4, 4))
        X_WG[..., :3, 0] = x[:, None, :]
        X_WG[..., :3, 1] = y
        X_WG[..., :3, 2] = z
        X_WG[..., :3, 3] = center[:, None, :]
        X_WG[..., 3, 3] = 1.0
        X_WG, pair_ids = X_WG.reshape(-1, 4, 4), np.repeat(np.arange(P), n)
        shift = self._pad_shift(points, center, pairs.distance, x, u, v, phi).reshape(-1)
        # Slide no lower than the table allows (a hand that then still hits the table is rejected later).
        room = lowest_z(X_WG, pairs.opening[pair_ids]) - (table_z + cfg.table_clearance)
        descent = np.maximum(-X_WG[:, 2, 2], 1e-9)
        limit = gripper.PAD_LENGTH / 2 - cfg.pad_edge_margin
        shift = np.clip(np.minimum(shift, room / descent), -limit, limit)
        X_WG[:, :3, 3] += shift[:, None] * X_WG[:, :3, 2]
        # The near pad keeps width_margin / 2 from the seen seed; the rest of the opening goes to the far side,
        # where an inferred wall may lie further out than the visible extent (0 for a seen pair).
        far_slack = (pairs.opening - pairs.distance - cfg.width_margin) / 2
        X_WG[:, :3, 3] += far_slack[pair_ids, None] * X_WG[:, :3, 0]
        return X_WG, pair_ids

    def _pad_shift(
        self,
        points: np.ndarray,
        center: np.ndarray,
        distance: np.ndarray,
        x: np.ndarray,
        u: np.ndarray,
        v: np.ndarray,
        phi: np.ndarray,
    ) -> np.ndarray:
        """(P, n) slide of G along z_G that puts the pads over the points seen between them (step 4), before
        the limits (contacts on the pads, hand above the table) that ``_poses`` applies.

        With z_G = cos(phi) u + sin(phi) v and v = x u, y_G = z_G x x_G = sin(phi) u - cos(phi) v, so the
        local coordinates of every neighbour follow from its u and v components for all approaches at once.
        """
        cfg = self.config
        half_pad = gripper.PAD_LENGTH / 2
        # The centres' neighbours each have the seed (distance 0), so no pair's group is empty.
        reach = np.sqrt((distance / 2) ** 2 + (gripper.PAD_WIDTH / 2) ** 2 + (2 * half_pad) ** 2)
        neighbours = cKDTree(points).query_ball_point(center, reach, return_sorted=False)
        counts = np.fromiter((len(nb) for nb in neighbours), dtype=np.int64, count=len(neighbours))
        pair_ids = np.repeat(np.arange(len(center)), counts)
        offsets = (
            points[np.concatenate([np.asarray(nb, dtype=np.int64) for nb in neighbours])] - center[pair_ids]
        )
        local_x = np.abs(np.einsum("ej,ej->e", offsets, x[pair_ids]))
        along_u = np.einsum("ej,ej->e", offsets, u[pair_ids])[:, None]
        along_v = np.einsum("ej,ej->e", offsets, v[pair_ids])[:, None]
        cos, sin = np.cos(phi)[pair_ids], np.sin(phi)[pair_ids]
        local_z = cos * along_u + sin * along_v
        local_y = np.abs(sin * along_u - cos * along_v)
        between = (
            (local_x <= distance[pair_ids] / 2 + cfg.contact_radius)[:, None]
            & (local_y <= gripper.PAD_WIDTH / 2)
            & (np.abs(local_z) <= 2 * half_pad)
        )
        # Per pair and approach, the span of local z between the pads; the seed itself sits at z = 0.
        starts = np.concatenate([[0], np.cumsum(counts)[:-1]])
        z_lo = np.minimum(np.minimum.reduceat(np.where(between, local_z, np.inf), starts, axis=0), 0.0)
        z_hi = np.maximum(np.maximum.reduceat(np.where(between, local_z, -np.inf), starts, axis=0), 0.0)
        lo, hi = z_lo + half_pad, z_hi - half_pad
        return np.where(lo <= hi, np.clip(0.0, lo, hi), (z_lo + z_hi) / 2)

    def score(self, X_WG: np.ndarray, quality: np.ndarray, points: np.ndarray) -> np.ndarray:
        """Stability score in [0, 1]: w_a antipodal + w_c centring + w_t top.

        - antipodal: the contact-pair quality, the product over both contacts of 1 - angle/atan(mu), where
          angle is between the contact normal and the closing axis (an inferred contact: its assumed
          vertical wall's normal, times ``inferred_discount``; an edge pinch has two inferred contacts);
        - centring: 1 - (distance of the segment's bounding-box centre from G's origin across the pads,
          i.e. in the y_G z_G plane) / (half the box diagonal), clipped at 0: an off-centre mass twists
          in the pads;
        - top: max(0, -z_G . z_W), approaching from above is easier for the arm to reach.
        """
        cfg = self.config
        lower, upper = points.min(axis=0), points.max(axis=0)
        mass_center, scale = (lower + upper) / 2, max(np.linalg.norm(upper - lower) / 2, 1e-3)
        offset = mass_center - X_WG[:, :3, 3]
        across = np.hypot(
            np.einsum("kj,kj->k", offset, X_WG[:, :3, 1]), np.einsum("kj,kj->k", offset, X_WG[:, :3, 2])
        )
        centring = np.clip(1.0 - across / scale, 0.0, 1.0)
        top = np.clip(-X_WG[:, 2, 2], 0.0, 1.0)
        antipodal = np.clip(quality, 0.0, 1.0)
        return cfg.weight_antipodal * antipodal + cfg.weight_centring * centring + cfg.weight_top * top


def _between_pads(points: np.ndarray, X_WG: np.ndarray, opening: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Every point in every candidate's G (K, M, 3), and which lie between its open pads (K, M)."""
    local = points @ X_WG[:, :3, :3] - np.einsum("kj,kji->ki", X_WG[:, :3, 3], X_WG[:, :3, :3])[:, None, :]
    between = ((np.abs(local[..., 0]) <= opening[:, None] / 2) & (np.abs(local[..., 1]) <= gripper.PAD_WIDTH / 2)
               & (np.abs(local[..., 2]) <= gripper.PAD_LENGTH / 2))
    return local, between


def _wall_upright(points: np.ndarray, X_WG: np.ndarray, opening: np.ndarray, cone: float,
                  min_points: int = 5) -> np.ndarray:
    """(K,) whether the wall between a rim pinch's pads stands within ``cone`` of z_G (step 4c): the slope of
    x_G over z_G fitted to the points between the pads. A flared bowl's wall runs across the pads, so its
    outer top edge and the inner face far down the far pad would make the two contacts."""
    if len(X_WG) == 0:
        return np.zeros(0, dtype=bool)
    local, between = _between_pads(points, X_WG, opening)
    count = between.sum(axis=1)
    weight = between / np.maximum(count, 1)[:, None]
    x, z = local[..., 0], local[..., 2]
    mean_x, mean_z = (weight * x).sum(axis=1), (weight * z).sum(axis=1)
    covariance = (weight * (x - mean_x[:, None]) * (z - mean_z[:, None])).sum(axis=1)
    variance = (weight * (z - mean_z[:, None]) ** 2).sum(axis=1)
    slope = np.abs(covariance) / np.maximum(variance, 1e-12)
    return (count >= min_points) & (slope <= np.tan(cone))


def _pad_contacts_ok(points: np.ndarray, normals: np.ndarray, X_WG: np.ndarray, opening: np.ndarray,
                     cone: float, patch: float = 0.002) -> np.ndarray:
    """(K,) whether the seen points where the closing pads will touch first make a frictional pinch (step 5b
    of the module doc). A pad's patch is the points between the pads within ``patch`` of the one nearest it
    along x_G (a flat wall touches all at once); the near patch's mean normal must face the near (-x_G) pad
    within ``cone``, and the line between the two patches' centres must lie within ``cone`` of x_G."""
    if len(X_WG) == 0:
        return np.zeros(0, dtype=bool)
    # Every point in every candidate's G at once (K x M): cheaper than gathering neighbour lists.
    local, between = _between_pads(points, X_WG, opening)
    x = local[..., 0]
    near = between & (x <= np.where(between, x, np.inf).min(axis=1, keepdims=True) + patch)
    far = between & (x >= np.where(between, x, -np.inf).max(axis=1, keepdims=True) - patch)
    near_normal = _unit(near.astype(float) @ normals + 1e-12)
    faces = -np.einsum("kj,kj->k", near_normal, X_WG[:, :3, 0]) >= np.cos(cone)
    centre = [(mask[:, None, :] @ local)[:, 0] / np.maximum(mask.sum(axis=1), 1)[:, None]
              for mask in (near.astype(float), far.astype(float))]
    line = centre[1] - centre[0]
    length = np.linalg.norm(line, axis=1)
    along = np.where(length > 1e-9, line[:, 0] / np.maximum(length, 1e-9), 1.0)
    return between.any(axis=1) & faces & (along >= np.cos(cone))


def _along_and_across(offsets: np.ndarray, axis: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(S, M) each offset's component along its row's horizontal axis and across it horizontally."""
    return np.einsum("smj,sj->sm", offsets, axis), np.einsum("smj,sj->sm", offsets, np.cross(axis, _UP))


def _local_tops(points: np.ndarray, seed_ids: np.ndarray, radius: float, band: float) -> np.ndarray:
    """(S,) whether each seed lies within ``band`` of the highest point within ``radius`` of it horizontally."""
    if len(seed_ids) == 0:
        return np.zeros(0, dtype=bool)
    seeds = points[seed_ids]
    neighbours = cKDTree(points[:, :2]).query_ball_point(seeds[:, :2], radius, return_sorted=False)
    highest = np.array([points[nb, 2].max() for nb in neighbours])
    return seeds[:, 2] >= highest - band


def _rim_run(t: np.ndarray, in_band: np.ndarray, step: float) -> np.ndarray:
    """(S, M) the points of each row's band that reach t = 0 (the seed) in ``step`` bins with no two empty
    bins in a row: the wall a rim pinch holds, not the far side of the container at the same height."""
    reach = gripper.MAX_OPENING
    bins = int(np.ceil(reach / step))
    index = np.floor(t / step).astype(np.int64) + bins  # the seed's bin is ``bins``
    inside = in_band & (index >= 0) & (index < 2 * bins)
    rows, cols = np.nonzero(inside)
    occupied = np.zeros((len(t), 2 * bins + 2), bool)
    occupied[rows, index[rows, cols]] = True
    gap = ~occupied[:, :-1] & ~occupied[:, 1:]  # bins b and b + 1 both empty
    above = np.where(gap[:, bins:].any(axis=1), gap[:, bins:].argmax(axis=1) + bins, 2 * bins)
    below_gaps = gap[:, :bins][:, ::-1]  # from bin bins - 1 downward
    below = np.where(below_gaps.any(axis=1), bins - below_gaps.argmax(axis=1), 0)
    return inside & (index > below[:, None]) & (index < above[:, None]) & occupied[:, [bins]]


def _wall_angle(t: np.ndarray, across: np.ndarray, in_slab: np.ndarray, half_width: float) -> np.ndarray:
    """(S,) angle (rad) between the axis and the horizontal normal of the slab's outermost wall along +t (m,
    horizontal), from the outermost points of the slab's two outer quarters (|across| > half_width / 2, so
    that they lie at least half_width apart); pi/2 where a quarter is empty (the slab runs off the object's
    end or corner, so the pads would not lie on it across their width)."""
    rows = np.arange(len(t))
    ends = []
    for side in (-1.0, 1.0):
        masked = np.where(in_slab & (side * across > half_width / 2), t, -np.inf)
        best = masked.argmax(axis=1)
        ends.append((masked[rows, best], across[rows, best]))
    with np.errstate(invalid="ignore"):
        step = np.abs(ends[1][0] - ends[0][0])
        angle = np.arctan2(step, ends[1][1] - ends[0][1])
    return np.where(np.isfinite(step), angle, np.pi / 2)


def _checked_segment(points: np.ndarray, normals: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The segment as float arrays with unit normals; a shape mismatch is the caller's error."""
    points = np.asarray(points, dtype=float).reshape(-1, 3)
    normals = np.asarray(normals, dtype=float).reshape(-1, 3)
    if points.shape != normals.shape:
        raise FgDrakeError(f"segment has {len(points)} points but {len(normals)} normals")
    norms = np.linalg.norm(normals, axis=1)
    good = norms > 1e-9
    return points[good], normals[good] / norms[good, None]


def _downsampled(points: np.ndarray, normals: np.ndarray, voxel: float) -> tuple[np.ndarray, np.ndarray]:
    """Points and normals averaged on a voxel grid (open3d), the normals renormalised."""
    if voxel <= 0 or len(points) == 0:
        return points, normals
    pcd = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(points))
    pcd.normals = o3d.utility.Vector3dVector(normals)
    coarse = pcd.voxel_down_sample(voxel)
    coarse_normals = np.asarray(coarse.normals)
    good = np.linalg.norm(coarse_normals, axis=1) > 1e-6
    return np.asarray(coarse.points)[good], _unit(coarse_normals[good])


def farthest_subset(
    candidates: list[GraspCandidate], count: int, approach_scale: float
) -> list[GraspCandidate]:
    """``count`` candidates spread by FPS on (centre, approach_scale * approach), starting from the first
    (best) one, returned sorted by score; all of them when there are no more than ``count``."""
    if len(candidates) <= count:
        return list(candidates)
    features = np.array([np.concatenate([c.position, approach_scale * c.approach]) for c in candidates])
    chosen = np.sort(fpsample.fps_sampling(features, count, start_idx=0))
    return sorted((candidates[i] for i in chosen), key=lambda c: -c.score)
