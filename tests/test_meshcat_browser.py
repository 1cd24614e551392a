"""The station's meshcat scene and the robot's beliefs (cloud, grasps, label) as a real headless Chromium
shows them: the paths reach the page's scene tree and the robot shows up in the pixels.
"""

import io

import numpy as np
import pytest
from PIL import Image

from fg_drake.errors import FgDrakeError
from fg_drake.paths import scenarios_dir
from fg_drake.scenario import load_scenario
from fg_drake.trials.pick import TrialSetup, build_sim, draw_scene, perceive
from fg_drake.trials.runner import start_meshcat
from fg_drake.viz.chromium import CHROMIUM, ChromiumPage
from fg_drake.viz.cloud import draw_cloud
from fg_drake.viz.grasps import draw_grasps
from fg_drake.viz.label import draw_label, label_pose_above
from fg_drake.viz.snapshot import save_screenshot, scene_paths, wait_for_scene

pytestmark = pytest.mark.skipif(
    not CHROMIUM.exists(), reason=f"no headless browser at {CHROMIUM} (apt-get install -y chromium)"
)

ROBOT = "/drake/illustration/gen3"
BELIEFS = ("/fg/cloud", "/fg/grasps/0", "/fg/grasps/chosen/box0", "/fg/label")
MIN_STD = 10.0  # grey levels; a blank page is ~0


@pytest.fixture(scope="module")
def meshcat(tmp_path_factory):
    """A quickstart station published to meshcat, with the target's cloud, grasps and label drawn over it."""
    setup = TrialSetup.create(
        load_scenario(scenarios_dir() / "quickstart.yaml"), tmp_path_factory.mktemp("cache")
    )
    meshcat = start_meshcat()
    objects, poses = draw_scene(setup, np.random.default_rng(0))
    sim = build_sim(setup, objects, poses, meshcat)
    names = [o.name for o in objects]
    sim.advance(0.1)
    perception = perceive(sim, setup, np.random.default_rng(1))
    segment, candidates = perception.target, perception.candidates
    assert candidates, perception.reason
    draw_cloud(meshcat, "/fg/cloud", segment.points, point_size=0.004)
    draw_grasps(meshcat, "/fg/grasps", candidates[:8], chosen=0)
    draw_label(
        meshcat, "/fg/label", f"{names[0]}\ngrasp {candidates[0].score:.2f}", label_pose_above(segment.bounds)
    )
    meshcat.SetCameraPose(segment.centroid + np.array([-0.5, -0.6, 0.45]), segment.centroid)
    return meshcat


def _gray(png: bytes) -> np.ndarray:
    return np.asarray(Image.open(io.BytesIO(png)).convert("L"), dtype=float)


def test_scene_tree_and_pixels_show_the_robot(meshcat):
    with ChromiumPage(meshcat.web_url(), 640, 480) as page:
        tree = wait_for_scene(page, [ROBOT, *BELIEFS])
        assert any(p.startswith(f"{ROBOT}/") and p.endswith("<object>") for p in tree)  # robot meshes loaded
        with_robot = _gray(page.screenshot())
        meshcat.SetProperty("/drake", "visible", False)
        try:
            page.wait_for(
                "viewer.scene_tree.children['drake'].object.visible === false", 10, "/drake to be hidden"
            )
            page.evaluate("new Promise(done => requestAnimationFrame(() => requestAnimationFrame(done)))")
            without_robot = _gray(page.screenshot())
        finally:
            meshcat.SetProperty("/drake", "visible", True)
        assert set(scene_paths(page)) >= {ROBOT, *BELIEFS}
        with pytest.raises(FgDrakeError, match="/fg/never_drawn"):
            wait_for_scene(page, ["/fg/never_drawn"], timeout=1.0)
    assert with_robot.shape == (480, 640) and with_robot.std() > MIN_STD
    changed = np.abs(with_robot - without_robot) > 20
    assert changed.mean() > 0.05  # the robot, table and objects cover a good part of the view


def test_save_screenshot_writes_a_picture(meshcat, tmp_path):
    out = save_screenshot(
        meshcat.web_url(),
        tmp_path / "shots" / "scene.png",
        wait_for=[ROBOT, "/fg/label"],
        width=320,
        height=240,
    )
    image = _gray(out.read_bytes())
    assert image.shape == (240, 320) and image.std() > MIN_STD
