"""The station diagram: ports, cameras that see the object, drivers that hold the arm, and a whole pick trial."""


import numpy as np
import pytest

from fg_drake.paths import scenarios_dir
from fg_drake.scenario import load_scenario
from fg_drake.trials import pick
from fg_drake.trials.pick import TrialSetup, build_sim, draw_scene, run_pick_trial


@pytest.fixture(scope="module")
def setup(tmp_path_factory):
    scenario = load_scenario(scenarios_dir() / "quickstart.yaml")
    return TrialSetup.create(scenario, tmp_path_factory.mktemp("cache"))


def test_station_ports_and_images(setup):
    objects, poses = draw_scene(setup, np.random.default_rng(0))
    sim = build_sim(setup, objects, poses, None)
    names = [o.name for o in objects]
    diagram = sim.station.diagram
    for port in ("arm.desired_state", "gripper.command_width", "gripper.command_force"):
        assert diagram.HasInputPort(port)
    for port in ("arm.state", "gripper.state", "gripper.measured_width", "wrist.color", "wrist.depth",
                 "wrist.label", "wrist.pose", "gripper.pose", "body_poses", "contact_results"):
        assert diagram.HasOutputPort(port)
    sim.advance(0.3)
    depth = np.array(sim.output("wrist.depth").data)[..., 0]
    label = np.array(sim.output("wrist.label").data)[..., 0]
    assert depth.shape == (480, 640)
    assert np.isfinite(depth).mean() > 0.5  # the table fills most of the view
    plant = sim.station.plant
    body = plant.GetBodyByName(sim.station.scene_objects[0].body_name, sim.station.objects[names[0]])
    assert (label == int(body.index())).sum() > 100  # the plant labels each body's pixels with its index
    X_WG = setup.planning.X_WG(sim.output("arm.state")[:7])  # forward kinematics of the planner's own model
    np.testing.assert_allclose(sim.output("gripper.pose").GetAsMatrix4(), X_WG.GetAsMatrix4(), atol=2e-3)


def test_arm_holds_its_pose_under_gravity(setup):
    objects, poses = draw_scene(setup, np.random.default_rng(1))
    sim = build_sim(setup, objects, poses, None)
    plant = sim.station.plant
    q0 = plant.GetPositions(plant.GetMyContextFromRoot(sim.context), sim.station.arm)
    sim.advance(1.0)
    q1 = plant.GetPositions(plant.GetMyContextFromRoot(sim.context), sim.station.arm)
    assert np.max(np.abs(q1 - q0)) < 2e-3


def _stable(record) -> dict:
    data = record.__dict__.copy()
    data.pop("wall_seconds")
    data["stages"] = {k: (v.passed, v.reason) for k, v in record.stages.items()}
    return data


def test_pick_trial_is_deterministic_and_recorded(setup):
    first = run_pick_trial(setup, 3)
    second = run_pick_trial(setup, 3)
    assert _stable(first) == _stable(second)
    assert set(first.stages) <= {"perception", "planning", "action"}
    assert first.stages["perception"].passed and first.details["candidates"] > 0


def test_a_diverged_simulation_is_a_recorded_failure_not_an_abort(setup, monkeypatch):
    def perceive_into_nan(sim, *args):
        plant_context = sim.station.plant.GetMyMutableContextFromRoot(sim.context)
        state = plant_context.get_mutable_discrete_state_vector()  # the plant's setters refuse NaN themselves
        state.SetAtIndex(state.size() - 1, np.nan)
        sim.advance(0.01)  # Drake's own check would end the process here

    monkeypatch.setattr(pick, "perceive", perceive_into_nan)
    record = run_pick_trial(setup, 0)
    assert list(record.stages) == ["perception"]
    assert not record.stages["perception"].passed
    assert "diverged" in record.stages["perception"].reason
