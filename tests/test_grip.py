"""The grip force chosen per grasp: the seen object's weight as solid columns, its torque about the closing
axis, and the rule that picks the light or the full force."""

import numpy as np
import pytest

from fg_drake.grasping.grip import GRAVITY, gravity_torque, grip_force
from fg_drake.paths import scenarios_dir
from fg_drake.scenario import ScenarioError, load_scenario

DENSITY = 500.0
LENGTH, WIDTH, HEIGHT = 0.40, 0.05, 0.05  # a bar along y_W on the table (z = 0)


def bar_top(spacing: float = 0.0025) -> np.ndarray:
    """The bar's top face as the camera sees it from above: points at z = HEIGHT over x in [0.50, 0.55]."""
    xs = 0.50 + spacing / 2 + spacing * np.arange(round(WIDTH / spacing))
    ys = -LENGTH / 2 + spacing / 2 + spacing * np.arange(round(LENGTH / spacing))
    x, y = np.meshgrid(xs, ys)
    return np.column_stack([x.ravel(), y.ravel(), np.full(x.size, HEIGHT)])


def grasp(y: float, closing_axis: np.ndarray) -> np.ndarray:
    """A top-down grasp on the bar at height HEIGHT / 2 and position y, closing along ``closing_axis``."""
    x_axis = closing_axis / np.linalg.norm(closing_axis)
    z_axis = np.array([0.0, 0.0, -1.0])
    X_WG = np.eye(4)
    X_WG[:3, :3] = np.column_stack([x_axis, np.cross(z_axis, x_axis), z_axis])
    X_WG[:3, 3] = [0.525, y, HEIGHT / 2]
    return X_WG


def test_a_bar_held_by_one_end_twists_by_its_weight_times_the_lever():
    mass = DENSITY * LENGTH * WIDTH * HEIGHT
    torque = gravity_torque(bar_top(), grasp(-0.18, np.array([1.0, 0, 0])), 0.0, DENSITY)
    assert torque == pytest.approx(mass * GRAVITY * 0.18, rel=0.01)


@pytest.mark.parametrize("y, axis", [(0.0, (1.0, 0, 0)), (-0.18, (0, 1.0, 0))])
def test_no_twist_when_held_at_the_middle_or_closing_along_the_bar(y, axis):
    """Held at its centre of mass, or with the fingers' axis along the bar, the weight has no lever about it."""
    assert gravity_torque(bar_top(), grasp(y, np.array(axis)), 0.0, DENSITY) == pytest.approx(0.0, abs=1e-3)


def test_nothing_seen_weighs_nothing():
    assert gravity_torque(np.zeros((0, 3)), grasp(0.0, np.array([1.0, 0, 0])), 0.0, DENSITY) == 0.0


def test_the_light_force_unless_the_torque_reaches_the_limit():
    assert grip_force(60.0, 235.0, torque=0.1, full_torque=0.3) == 60.0
    assert grip_force(60.0, 235.0, torque=0.3, full_torque=0.3) == 235.0
    assert grip_force(0.0, 235.0, torque=0.0, full_torque=0.3) == 235.0  # no light force: always the full one


def test_a_light_force_above_the_grip_force_is_refused(tmp_path):
    path = tmp_path / "scenario.yaml"
    path.write_text("robot:\n  grip_force: 100.0\n  light_grip_force: 150.0\n")
    with pytest.raises(ScenarioError, match="robot.light_grip_force: 150.0 N"):
        load_scenario(path)


def test_the_tog_scenarios_grip_lightly_unless_the_object_twists():
    for path in sorted((scenarios_dir() / "tog").glob("*.yaml")):
        robot = load_scenario(path).robot
        assert (robot.light_grip_force, robot.grip_force) == (60.0, 235.0), path.name
