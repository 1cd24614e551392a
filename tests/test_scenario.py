"""Scenario loading: defaults, overrides, and one clear error naming the file, line and key for bad input."""

from pathlib import Path

import pytest

from fg_drake.cli import main
from fg_drake.errors import FgDrakeError, ScenarioError
from fg_drake.paths import scenarios_dir
from fg_drake.scenario import Scenario, load_scenario


def write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "scenario.yaml"
    path.write_text(text)
    return path


def test_quickstart_loads_with_defaults():
    scenario = load_scenario(scenarios_dir() / "quickstart.yaml")
    assert isinstance(scenario, Scenario)
    assert scenario.plant_config.discrete_contact_approximation == "sap"
    assert "wrist" in scenario.cameras and scenario.cameras["wrist"].depth
    assert [o.name for o in scenario.objects] == ["box", "can", "block", "bottle"]
    assert len(scenario.directives) >= 4


def test_overrides_apply(tmp_path):
    scenario = load_scenario(write(tmp_path, "random_seed: 1\n"), {"trials.count": 3, "random_seed": 5})
    assert scenario.trials.count == 3 and scenario.random_seed == 5
    with pytest.raises(ScenarioError, match=r"override 'sampler' names a section, not a key: .*'sampler\.num_seeds'"):
        load_scenario(write(tmp_path, "random_seed: 1\n"), {"sampler": {"num_grasps": 50}})
    with pytest.raises(ScenarioError, match="override 'sampler.grasps' names no scenario key"):
        load_scenario(write(tmp_path, "random_seed: 1\n"), {"sampler.grasps": 50})
    with pytest.raises(ScenarioError, match="override 'tog.method' names no scenario key"):  # no tog section
        load_scenario(write(tmp_path, "random_seed: 1\n"), {"tog.method": "tag"})


def test_set_overrides_any_key_with_a_yaml_value_of_the_keys_kind(tmp_path):
    from fg_drake.trials.cli import parse_settings

    overrides = parse_settings(["sampler.rim_pinch=true", "sampler.friction=1", "tog.distractors=[2, 4]",
                                "tog.clip_path=~/clip"])
    assert overrides == {"sampler.rim_pinch": True, "sampler.friction": 1, "tog.distractors": [2, 4],
                         "tog.clip_path": "~/clip"}
    scenario = load_scenario(scenarios_dir() / "tog" / "clutter_light.yaml", overrides)
    assert scenario.sampler.rim_pinch is True and scenario.tog.distractors == [2, 4]
    assert isinstance(scenario.sampler.friction, float) and scenario.sampler.friction == 1.0
    path = write(tmp_path, "random_seed: 1\n")
    for key, value, expected in (("trials.count", "3", "int"), ("sampler.rim_pinch", 1, "bool"),
                                 ("trials.count", True, "int"), ("sampler.friction", "high", "float")):
        with pytest.raises(ScenarioError, match=rf"override '{key}': expected a {expected} .* got {value!r}"):
            load_scenario(path, {key: value})
    with pytest.raises(FgDrakeError, match="--set 'sampler.rim_pinch': expected KEY=VALUE"):
        parse_settings(["sampler.rim_pinch"])
    with pytest.raises(FgDrakeError, match="not valid YAML"):
        parse_settings(["tog.distractors=[2, 4"])


@pytest.mark.parametrize("path", sorted(scenarios_dir().rglob("*.yaml")), ids=lambda p: p.name)
def test_every_shipped_scenario_loads(path):
    assert load_scenario(path).source_path == str(path.resolve())


def test_sampler_keys_load_from_yaml(tmp_path):
    """Every kind of sampler key (bool, float, list) reaches SamplerConfig: pydrake's yaml needs real type
    hints, so a postponed-annotations module made the whole section unloadable."""
    text = "sampler:\n  rim_pinch: false\n  friction: 0.4\n  rim_lifts: [0.01]\n"
    sampler = load_scenario(write(tmp_path, text)).sampler
    assert (sampler.rim_pinch, sampler.friction, sampler.rim_lifts) == (False, 0.4, [0.01])


@pytest.mark.parametrize(
    "text, expected",
    [
        ("trials:\n  count: 3\n  hold_secs: 2\n", ["scenario.yaml:3", "trials.hold_secs", "hold_seconds"]),
        ("objects:\n  - name: a\n    sise: [1, 2, 3]\n", ["scenario.yaml:3", "objects[0].sise"]),
        ("trials:\n  count: many\n", ["scenario.yaml:2", "trials.count", "int", "many"]),
        ("plant_config:\n  time_stepp: 0.001\n", ["scenario.yaml:2", "plant_config.time_stepp"]),
        ("objects:\n  - name: a\n    shape: cone\n", ["objects[0]", "shape", "cone"]),
        ("objects:\n  - name: a\n    shape: cylinder\n    size: [0.1]\n", ["objects[0]", "size", "2 positive"]),
        ("robot:\n  grip_force: 500\n", ["robot.grip_force", "500"]),
        ("cameras:\n  wrist:\n    widht: 640\n", ["scenario.yaml:3", "cameras.wrist.widht"]),
        ("- 1\n- 2\n", ["top level must be a mapping"]),
        (
            "directives:\n- add_model: {name: gen3, file: package://fg_drake/kinova_gen3/nope.urdf}\n",
            ["directives[0].add_model.file", "nope.urdf"],
        ),
        (
            "directives:\n- add_model: {name: gen3, file: package://nopkg/a.urdf}\n",
            ["directives[0].add_model.file", "nopkg"],
        ),
    ],
)
def test_bad_input_names_the_key(tmp_path, text, expected):
    path = write(tmp_path, text)
    with pytest.raises(ScenarioError) as info:
        load_scenario(path)
    message = str(info.value)
    assert str(path) in message
    for part in expected:
        assert part in message


def test_cli_exits_2_with_one_line(tmp_path, capsys):
    path = write(tmp_path, "trials:\n  cout: 3\n")
    assert main(["run", str(path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "trials.cout" in err[0] and str(path) in err[0]


def test_missing_file_is_an_error(tmp_path, capsys):
    assert main(["run", str(tmp_path / "nope.yaml")]) == 2
    assert "not found" in capsys.readouterr().err


def test_scenario_reference_is_current():
    from fg_drake.scenario_reference import reference

    path = Path(__file__).resolve().parents[1] / "docs" / "scenario.md"
    assert path.read_text() == reference(), "regenerate: python -m fg_drake.scenario_reference > docs/scenario.md"
