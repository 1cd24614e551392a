"""The SimTaskGrasp builder on a few small instances, built serially: the format reads back, labels follow the
annotation table, a rerun skips finished instances, a corrupt shard is reported and rebuilt, bad settings and
an unreachable Ray head are refused."""

import json
import shutil
import time
from dataclasses import replace

import numpy as np
import pytest
from scipy.spatial import cKDTree

from fg_drake.cli import main
from fg_drake.errors import FgDrakeError
from fg_drake.grasping import gripper
from fg_drake.grasping.ground_truth import TablePlane, labeler_for
from fg_drake.learning.dataset_build import (
    BuildConfig,
    Job,
    _posed,
    build_dataset,
    build_instance,
    catalog_jobs,
)
from fg_drake.learning.dataset_format import read_index, read_shard
from fg_drake.objects.annotations import compatible_tasks, task_rule
from fg_drake.objects.catalog import generate
from fg_drake.objects.stable_poses import stable_poses
from fg_drake.ray_cluster import check_reachable
from fg_drake.vocabulary import TASKS

CONFIG = BuildConfig(views=4, width=96, height=72, crop=32, max_fused_points=1500, max_partial_points=300)
CLASSES = ("mug", "knife")
INSTANCES = 2


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    root = tmp_path_factory.mktemp("simtaskgrasp")
    report = build_dataset(root, catalog_jobs(CLASSES, INSTANCES), CONFIG, workers=0, progress=False)
    return root, report


def shards(root):
    index = read_index(root)
    return index, [read_shard(root, record, index.tasks) for record in index.instances]


def test_format_reads_back(built):
    root, report = built
    index, loaded = shards(root)
    assert index.tasks == TASKS and index.classes == tuple(sorted(CLASSES))
    assert sorted(report.built) == sorted(r.instance_id for r in index.instances) and len(report.built) == 4
    assert report.splits_note is not None and "class" in report.splits_note  # 2 classes hold no 4 folds
    for shard in loaded:
        assert shard.rgb.shape == (CONFIG.views, CONFIG.crop, CONFIG.crop, 3) and shard.num_views == CONFIG.views
        assert 0 < len(shard.fused_cloud) <= CONFIG.max_fused_points
        assert all(0 < len(shard.partial_cloud(v)) <= CONFIG.max_partial_points for v in range(CONFIG.views))
        assert 0 < len(shard.X_OG) <= CONFIG.grasps
        R = shard.X_OG[:, :3, :3]
        assert np.allclose(R @ R.transpose(0, 2, 1), np.eye(3), atol=1e-6)
        assert ((shard.widths > 0) & (shard.widths <= gripper.MAX_OPENING + 1e-6)).all()
        assert ((shard.sampler_scores >= 0) & (shard.sampler_scores <= 1)).all()
        lower, upper = shard.fused_cloud.min(axis=0), shard.fused_cloud.max(axis=0)
        centres = shard.X_OG[:, :3, 3]
        assert ((centres > lower - 0.03) & (centres < upper + 0.03)).all()  # grasps sit on the object
        # Each view's cloud faces its camera: the points lie in front of it (+z_C).
        p_C = (shard.partial_cloud(0) - shard.X_OC[0, :3, 3]) @ shard.X_OC[0, :3, :3]
        assert (p_C[:, 2] > 0).all()


def test_labels_follow_the_annotation_table(built):
    root, _ = built
    _, loaded = shards(root)
    for shard in loaded:
        expected = np.array([task in compatible_tasks(shard.class_name) for task in TASKS])
        assert (shard.compatible == expected).all()
        assert (shard.labels[:, ~shard.compatible] == 0).all()  # incompatible tasks: only negatives
        assert np.isin(shard.labels, (0, 1)).all()
    knife_positive = sum(int(s.labels[:, TASKS.index("cut")].sum()) for s in loaded if s.class_name == "knife")
    assert knife_positive > 0

    mug = next(s for s in loaded if s.instance_id == "mug_000")
    column = {task: mug.labels[:, TASKS.index(task)].astype(bool) for task in ("drink", "pick up", "hang")}
    assert column["drink"].any(), "mug_000 should have a handle grasp"
    assert not (column["drink"] & column["hang"]).any()  # drink holds the handle, hang leaves it free
    assert (column["pick up"] | ~column["drink"]).all()
    labeler = labeler_for(generate("mug", 0))
    for g in np.flatnonzero(column["drink"]):
        contact = labeler.contact(mug.X_OG[g], float(mug.widths[g]))  # the table only removes grasps
        assert contact.stable and contact.touched_parts == {"handle"}


def test_part_labels_add_the_grasps_on_the_right_parts_that_the_close_calls_unstable(built):
    root, _ = built
    _, loaded = shards(root)
    for shard in loaded:
        assert (shard.part_labels[shard.labels == 1] == 1).all()
        assert (shard.part_labels[:, ~shard.compatible] == 0).all()
    mug = next(s for s in loaded if s.instance_id == "mug_000")
    labeler = labeler_for(generate("mug", 0))
    for g, t in zip(*np.nonzero(mug.part_labels != mug.labels)):
        contact = labeler.contact(mug.X_OG[g], float(mug.widths[g]))
        assert not contact.stable and contact.touched_parts, contact.reason
        assert labeler.label(contact, TASKS[t]).compatible
    assert (~mug.stable).any() and mug.stable.any()
    for g in range(len(mug.X_OG)):  # the close's verdict; a table can only take stability away
        if mug.stable[g]:
            assert labeler.contact(mug.X_OG[g], float(mug.widths[g])).stable
        else:
            assert not labeler.contact(mug.X_OG[g], float(mug.widths[g]), TablePlane.level(0.0)).stable


def test_point_parts_put_every_point_on_the_part_it_was_rendered_on(built):
    root, _ = built
    _, loaded = shards(root)
    for shard in loaded:
        parts = shard.point_parts
        job = Job(shard.class_name, int(shard.instance_id.rsplit("_", 1)[1]))
        posed = _posed(generate(job.class_name, job.instance), CONFIG, job)
        assert parts.names == tuple(posed.parts) and (parts.fused >= 0).mean() > 0.99
        rules = [task_rule(shard.class_name, task) for task in TASKS]
        assert (parts.grasp == [[r is not None and n in r.grasp for r in rules] for n in parts.names]).all()
        surface = [posed.parts[name].sample(4000, seed=0) for name in parts.names]
        owner = np.repeat(np.arange(len(surface)), [len(s) for s in surface])
        nearest = cKDTree(np.concatenate(surface))
        for cloud, indices in ((shard.fused_cloud, parts.fused), (shard.partial_points, parts.partial)):
            distance, closest = nearest.query(cloud[indices >= 0])
            assert np.median(distance) < 0.004  # the posed meshes are the shard's frame
            assert (owner[closest] == indices[indices >= 0]).mean() > 0.9, shard.instance_id  # its own part (depth noise blurs seams)
    knife = next(s for s in loaded if s.class_name == "knife")
    assert knife.point_parts.grasp[:, TASKS.index("cut")].tolist() == [n == "handle" for n in knife.point_parts.names]


def test_point_colours_are_the_colours_of_the_parts_the_points_lie_on(built):
    """Where two parts differ in material, their points' colours differ the same way (on the channel where the
    materials differ most), in the fused and in the single-view clouds."""
    root, _ = built
    _, loaded = shards(root)
    compared = 0
    for shard in loaded:
        names = shard.point_parts.names
        rgba = generate(shard.class_name, int(shard.instance_id.rsplit("_", 1)[1])).color_rgba
        for colours, parts in ((shard.fused_colours, shard.point_parts.fused),
                               (shard.partial_colours, shard.point_parts.partial)):
            assert colours.dtype == np.uint8 and len(colours) == len(parts)
            for i, first in enumerate(names):
                for j, second in enumerate(names[:i]):
                    difference = np.subtract(rgba[first][:3], rgba[second][:3])
                    if np.abs(difference).max() < 0.2 or min((parts == i).sum(), (parts == j).sum()) < 20:
                        continue
                    channel = int(np.argmax(np.abs(difference)))
                    seen = colours[parts == i, channel].mean() - colours[parts == j, channel].mean()
                    assert np.sign(seen) == np.sign(difference[channel]), (shard.instance_id, first, second)
                    compared += 1
    assert compared >= 2


def test_rerun_skips_finished_and_rebuilds_a_corrupt_shard(built):
    root, _ = built
    index, before = shards(root)
    mtimes = {r.instance_id: (root / r.shard).stat().st_mtime_ns for r in index.instances}
    report = build_dataset(root, catalog_jobs(CLASSES, INSTANCES), CONFIG, workers=0, progress=False)
    assert report.built == {} and sorted(report.skipped) == sorted(mtimes)
    assert {r.instance_id: (root / r.shard).stat().st_mtime_ns for r in index.instances} == mtimes

    victim = index.instances[1]
    path = root / victim.shard
    path.write_bytes(path.read_bytes()[:500])
    with pytest.raises(FgDrakeError, match=victim.instance_id):
        read_shard(root, victim, index.tasks)
    report = build_dataset(root, catalog_jobs(CLASSES, INSTANCES), CONFIG, workers=0, progress=False)
    assert list(report.built) == [victim.instance_id]
    assert str(path) in report.corrupt[victim.instance_id]
    rebuilt = read_shard(root, victim, index.tasks)
    assert np.array_equal(rebuilt.X_OG, before[1].X_OG) and np.array_equal(rebuilt.labels, before[1].labels)


def test_cli_resumes_and_refuses_other_settings(built, capsys):
    root, _ = built
    common = ["dataset", "build", "--out", str(root), "--classes", *CLASSES, "--instances", str(INSTANCES),
              "--render-size", "96", "72", "--crop", "32", "--fused-points", "1500", "--partial-points", "300",
              "--workers", "0"]
    assert main([*common, "--views", "4"]) == 0
    assert "0 built, 4 already valid" in capsys.readouterr().out
    assert main([*common, "--views", "6"]) == 2
    assert "views" in capsys.readouterr().err


def test_grasps_topped_up_without_the_table_are_labelled_without_it():
    """Asking for more grasps than the table pass gives tops up from a pass with no table in reach; those
    grasps are labelled with no table plane (a regression: the builder crashed on them)."""
    config = replace(CONFIG, grasps=400)
    shard = build_instance(Job("mug", 0), config)
    p_OC = np.einsum("gij,kj->gki", shard.X_OG[:, :3, :3], gripper.control_points()) + shard.X_OG[:, None, :3, 3]
    below_table = p_OC[..., 2].min(axis=1) < 0.0  # the table is z_O = 0: topped-up hands reach under it
    assert 25 < len(shard.X_OG) <= 400 and below_table.any()
    assert set(np.unique(shard.labels)) <= {0, 1}


def test_view_grasps_come_from_the_high_views_and_with_none_the_fused_cloud_decides():
    """``grasp_cloud: views`` samples on the single views from the wrist camera's elevation, with the table;
    with no view that high it tops up from the fused cloud, which is then exactly the fused build."""
    views = replace(CONFIG, views=6, grasp_cloud="views")
    shard = build_instance(Job("mug", 0), views)
    fused = build_instance(Job("mug", 0), replace(views, grasp_cloud="fused"))
    assert len(shard.X_OG) == views.grasps and not np.allclose(shard.X_OG, fused.X_OG)
    p_OC = np.einsum("gij,kj->gki", shard.X_OG[:, :3, :3], gripper.control_points()) + shard.X_OG[:, None, :3, 3]
    assert (p_OC[..., 2].min(axis=1) > 0.0).all()  # sampled with the table in reach
    none_high = build_instance(Job("mug", 0), replace(views, grasp_min_elevation_deg=89.0))
    assert np.array_equal(none_high.X_OG, fused.X_OG) and np.array_equal(none_high.labels, fused.labels)


def test_resting_poses_are_drawn_from_the_instances_own_and_rest_on_the_table():
    """``pose: resting`` turns each instance into one of its resting poses (drawn by probability, seeded by the
    job), so the dataset shows mugs on their side as the trials do; ``canonical`` leaves it as modelled."""
    resting = replace(CONFIG, pose="resting")
    drawn = set()
    for instance in range(6):
        obj = generate("mug", instance)
        posed = _posed(obj, resting, Job("mug", instance))
        assert _posed(obj, CONFIG, Job("mug", instance)) is obj
        assert posed.combined_mesh().bounds[0, 2] == pytest.approx(0.0, abs=1e-9)  # on the table plane
        poses = [X for X, _ in stable_poses(obj)]
        match = [i for i, X in enumerate(poses) if np.allclose(
            posed.combined_mesh().vertices, obj.combined_mesh().vertices @ X[:3, :3].T + X[:3, 3], atol=1e-9)]
        assert len(match) >= 1
        drawn.add(match[0])
        assert _posed(obj, resting, Job("mug", instance)).combined_mesh().vertices == pytest.approx(
            posed.combined_mesh().vertices)  # deterministic
    assert len(drawn) > 1  # not always the most probable pose


def test_a_build_recorded_before_the_grasp_and_pose_settings_resumes_at_their_defaults(built, tmp_path, capsys):
    root, _ = built
    copy = tmp_path / "old"
    shutil.copytree(root, copy)
    record = json.loads((copy / "build.json").read_text())
    for key in ("grasp_cloud", "grasp_min_elevation_deg", "pose"):
        del record["config"][key]
    (copy / "build.json").write_text(json.dumps(record))
    common = ["dataset", "build", "--out", str(copy), "--classes", *CLASSES, "--instances", str(INSTANCES),
              "--views", "4", "--render-size", "96", "72", "--crop", "32", "--fused-points", "1500",
              "--partial-points", "300", "--workers", "0"]
    assert main(common) == 0  # the settings it lacks were at their defaults then
    assert "0 built, 4 already valid" in capsys.readouterr().out
    assert main([*common, "--grasp-cloud", "views"]) == 2
    assert "grasp_cloud differ" in capsys.readouterr().err


def test_bad_input_is_refused(tmp_path):
    with pytest.raises(FgDrakeError, match="unknown object class 'teapot'"):
        catalog_jobs(["teapot"])
    with pytest.raises(FgDrakeError, match="views"):
        BuildConfig(views=0)
    with pytest.raises(FgDrakeError, match="'grasp_cloud' must be one of fused, views, got 'fuzed'"):
        BuildConfig(grasp_cloud="fuzed")
    with pytest.raises(FgDrakeError, match="'pose' must be one of canonical, resting, got 'lying'"):
        BuildConfig(pose="lying")
    start = time.perf_counter()
    with pytest.raises(FgDrakeError, match="no Ray cluster reachable"):
        check_reachable("127.0.0.1:9", timeout=1.0)
    with pytest.raises(FgDrakeError, match="HOST:PORT"):
        build_dataset(tmp_path / "ds", catalog_jobs(["mug"], 1), CONFIG, ray_address="nowhere")
    assert time.perf_counter() - start < 5.0
    assert not (tmp_path / "ds").exists()  # refused before anything was written


@pytest.mark.slow
def test_ray_build_matches_the_serial_one(built, tmp_path):
    root, _ = built
    build_dataset(tmp_path, catalog_jobs(["knife"], 1), CONFIG, workers=1, progress=False)
    record = read_index(tmp_path).instances[0]
    assert np.array_equal(read_shard(tmp_path, record).labels, read_shard(root, record).labels)
