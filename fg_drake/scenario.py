"""Scenario schema and loading.

A scenario is YAML in the Drake style (MultibodyPlantConfig, model directives, CameraConfig, all typed with
pydrake's yaml) plus fg_drake's own sections (objects, trials, planning). Loading first checks every key against
the schema so that an unknown key or a wrong type is one error naming the file, the line and the key path, never a
silent default; pydrake's typed loader then builds the objects.
"""



import dataclasses as dc
import types
import typing
from pathlib import Path

import numpy as np
import yaml
from pydrake.common.schema import Transform
from pydrake.common.yaml import yaml_load_typed
from pydrake.multibody.parsing import ModelDirective
from pydrake.multibody.plant import MultibodyPlantConfig
from pydrake.systems.sensors import CameraConfig
from pydrake.visualization import VisualizationConfig

from fg_drake.errors import FgDrakeError, ScenarioError
from fg_drake.grasping.sampler import SamplerConfig
from fg_drake.manipulation.config import ManipulationConfig, check_config
from fg_drake.trials.tog_config import TogConfig, check_tog_config

ARM_JOINTS = tuple(f"joint_{i}" for i in range(1, 8))
HOME_Q = (0.0, 0.26179939, np.pi, -2.26892803, 0.0, 0.95993109, np.pi / 2)


@dc.dataclass
class PlacementConfig:
    """Where an object is dropped: uniform in a box on the table, random yaw, resting on the table."""

    x: list[float] = dc.field(default_factory=lambda: [0.45, 0.60])
    y: list[float] = dc.field(default_factory=lambda: [-0.12, 0.12])
    yaw_deg: list[float] = dc.field(default_factory=lambda: [-180.0, 180.0])
    stable_pose: bool = True  # draw among the object's stable resting poses (catalog/custom objects)


@dc.dataclass
class ObjectConfig:
    """One object the scenario may place. ``source`` picks how it is made.

    - primitive: ``shape`` box (size = x, y, z), cylinder (size = radius, length) or sphere (size = radius);
    - catalog: ``class_name`` from the part-annotated catalog, ``instance`` index (-1 = drawn from the seed);
    - custom: ``path`` to a folder with object.yaml (relative paths are relative to the scenario file).
    """

    name: str = "object"
    source: str = "primitive"
    shape: str = "box"
    size: list[float] = dc.field(default_factory=lambda: [0.05, 0.05, 0.10])
    mass: float = 0.2
    color: list[float] = dc.field(default_factory=lambda: [0.8, 0.35, 0.2, 1.0])
    class_name: str = ""
    instance: int = -1
    path: str = ""
    placement: PlacementConfig = dc.field(default_factory=PlacementConfig)


@dc.dataclass
class RobotConfig:
    """Arm and gripper settings. The arm tracks joint positions through the plant's PD-controlled actuators."""

    home_q: list[float] = dc.field(default_factory=lambda: list(HOME_Q))
    observe_eye: list[float] = dc.field(default_factory=lambda: [0.30, 0.0, 0.55])  # wrist camera position, W
    observe_target: list[float] = dc.field(default_factory=lambda: [0.53, 0.0, 0.0])  # where it looks, W
    velocity_scale: float = 0.5  # fraction of the published joint velocity limits used by trajectories
    grip_force: float = 60.0  # N, within the 2F-85's 20-235 N
    # N the gripper closes with instead where the object's weight, as seen, twists the grasp about the fingers'
    # axis by less than full_grip_torque (fg_drake.grasping.grip); 0: always grip_force
    light_grip_force: float = 0.0
    full_grip_torque: float = 0.3  # N m
    nominal_density: float = 500.0  # kg/m^3 of the solid columns under the seen points (the weight's guess)
    close_speed: float = 0.1  # m/s


@dc.dataclass
class WorkspaceConfig:
    """The region perception keeps (world frame, m) and the table top height."""

    min: list[float] = dc.field(default_factory=lambda: [0.25, -0.40, -0.02])
    max: list[float] = dc.field(default_factory=lambda: [0.90, 0.40, 0.40])
    table_z: float = 0.0


@dc.dataclass
class PlanningConfig:
    """Inverse kinematics and motion settings."""

    pregrasp_distance: float = 0.10  # m back along the approach axis
    lift_height: float = 0.10  # m
    min_distance: float = 0.005  # m clearance from the table and obstacles in IK
    max_grasp_attempts: int = 5  # next-best candidates tried when a plan fails
    position_tolerance: float = 0.003  # m
    orientation_tolerance_deg: float = 2.0


@dc.dataclass
class TrialsConfig:
    """How many trials, what each draws, where records go."""

    count: int = 10
    objects_per_trial: int = 1
    settle_seconds: float = 0.8
    hold_seconds: float = 3.0
    lift_success_height: float = 0.05  # m the object must rise and stay raised
    output_dir: str = "runs/quickstart"
    # Trials one process runs before a fresh one replaces it: pydrake 1.51 never frees a station diagram (20-100 MB
    # a trial), so longer runs go to child processes (Ray workers with --workers). 0: all in this process.
    trials_per_process: int = 25


def _default_directives() -> list[ModelDirective]:
    text = """
directives:
- add_model: {name: gen3, file: package://fg_drake/kinova_gen3/gen3_7dof.urdf}
- add_weld: {parent: world, child: gen3::base_link}
- add_model: {name: gripper, file: package://fg_drake/robotiq_2f85/robotiq_2f85.sdf}
- add_weld:
    parent: gen3::end_effector_link
    child: gripper::robotiq_2f85_base_link
    X_PC: {rotation: !Rpy {deg: [0, 0, 0]}}  # see fg_drake/grasping/gripper.py: B is Robotiq's frame turned
- add_model: {name: table, file: package://fg_drake/table/table.sdf}
"""
    return yaml_load_typed(schema=_Directives, data=text).directives


@dc.dataclass
class _Directives:
    directives: list[ModelDirective] = dc.field(default_factory=list)


@dc.dataclass
class _Cameras:
    cameras: dict[str, CameraConfig] = dc.field(default_factory=dict)


def _default_cameras() -> dict[str, CameraConfig]:
    """A D435-like depth camera on the Gen3 bracelet, looking along the tool axis (eye-in-hand)."""
    text = """
cameras:
 wrist:
  name: wrist
  width: 640
  height: 480
  focal: !FocalLength {x: 385.0, y: 385.0}
  clipping_near: 0.05
  clipping_far: 3.0
  z_near: 0.11
  z_far: 3.0
  X_PB:
    base_frame: gen3::bracelet_link
    translation: [0.0, -0.05639, -0.058475]
    rotation: !Rpy {deg: [180, 0, 0]}
  renderer_name: vtk
  rgb: true
  depth: true
  label: true
"""
    return yaml_load_typed(schema=_Cameras, data=text).cameras


def _default_plant() -> MultibodyPlantConfig:
    return MultibodyPlantConfig(time_step=0.002, discrete_contact_approximation="sap")


@dc.dataclass
class Scenario:
    """Everything one run needs. Randomness flows from ``random_seed``."""

    random_seed: int = 0
    plant_config: MultibodyPlantConfig = dc.field(default_factory=_default_plant)
    directives: list[ModelDirective] = dc.field(default_factory=_default_directives)
    cameras: dict[str, CameraConfig] = dc.field(default_factory=_default_cameras)
    objects: list[ObjectConfig] = dc.field(default_factory=lambda: [ObjectConfig()])
    robot: RobotConfig = dc.field(default_factory=RobotConfig)
    workspace: WorkspaceConfig = dc.field(default_factory=WorkspaceConfig)
    sampler: SamplerConfig = dc.field(default_factory=SamplerConfig)
    planning: PlanningConfig = dc.field(default_factory=PlanningConfig)
    trials: TrialsConfig = dc.field(default_factory=TrialsConfig)
    manipulation: list[ManipulationConfig] = dc.field(default_factory=list)  # task-oriented manipulation trials
    tog: TogConfig | None = None  # task-oriented grasping trials (instruction, FoundationGrasp scoring)
    visualization: VisualizationConfig = dc.field(default_factory=VisualizationConfig)
    source_path: str = ""  # set by load_scenario; relative object paths resolve against it


VALID_SOURCES = ("primitive", "catalog", "custom")
VALID_SHAPES = {"box": 3, "cylinder": 2, "sphere": 1}


def load_scenario(path: str | Path, overrides: dict | None = None) -> Scenario:
    """Load and validate a scenario file. Raises ScenarioError naming the file, line and key."""
    path = Path(path)
    if not path.is_file():
        raise ScenarioError(f"{path}: scenario file not found")
    text = path.read_text()
    try:
        root = yaml.compose(text)
    except yaml.YAMLError as error:
        raise ScenarioError(f"{path}: not valid YAML: {error}") from None
    if root is not None:
        if not isinstance(root, yaml.MappingNode):
            raise ScenarioError(f"{path}:{root.start_mark.line + 1}: the top level must be a mapping of keys")
        _check_node(root, Scenario, "", path)
    try:
        scenario = yaml_load_typed(schema=Scenario, data=text) if root is not None else Scenario()
    except (RuntimeError, ValueError, TypeError) as error:
        raise ScenarioError(f"{path}: {error}") from None
    for key, value in (overrides or {}).items():
        _set_dotted(scenario, key, value, path)
    scenario.source_path = str(path.resolve())
    validate(scenario, path)
    return scenario


def _set_dotted(obj: object, dotted: str, value: object, path: Path) -> None:
    *parents, last = dotted.split(".")
    for name in parents:
        obj = getattr(obj, name, None)
    if obj is None or not hasattr(obj, last):
        raise ScenarioError(f"{path}: override '{dotted}' names no scenario key")
    current = getattr(obj, last)
    if dc.is_dataclass(current) and not isinstance(value, type(current)):
        raise ScenarioError(f"{path}: override '{dotted}' names a section, not a key: set its keys one by one "
                            f"('{dotted}.{dc.fields(current)[0].name}', ...)")
    if not _same_kind(value, current):
        raise ScenarioError(f"{path}: override '{dotted}': expected a {type(current).__name__} like the "
                            f"scenario's {current!r}, got {value!r}")
    setattr(obj, last, float(value) if isinstance(current, float) else value)


def _same_kind(value: object, current: object) -> bool:
    """Whether an override's value can take the place of the key's current one (an int for a float; a bool is
    not an int); a key whose value is None or another type takes anything, and validation judges it."""
    if isinstance(current, bool) or isinstance(value, bool):
        return isinstance(current, bool) == isinstance(value, bool) or current is None
    if isinstance(current, (int, float)):
        return isinstance(value, (int, float)) and (isinstance(current, float) or isinstance(value, int))
    if isinstance(current, (str, list, dict)):
        return isinstance(value, type(current))
    return True


def validate(scenario: Scenario, path: Path | str) -> None:
    """Semantic checks the types cannot express."""
    if not scenario.objects:
        raise ScenarioError(f"{path}: objects: at least one object is needed")
    for index, obj in enumerate(scenario.objects):
        where = f"{path}: objects[{index}] ({obj.name})"
        if obj.source not in VALID_SOURCES:
            raise ScenarioError(f"{where}.source: '{obj.source}' is not one of {', '.join(VALID_SOURCES)}")
        if obj.source == "primitive":
            if obj.shape not in VALID_SHAPES:
                raise ScenarioError(f"{where}.shape: '{obj.shape}' is not one of {', '.join(VALID_SHAPES)}")
            if len(obj.size) != VALID_SHAPES[obj.shape] or min(obj.size) <= 0:
                raise ScenarioError(
                    f"{where}.size: a {obj.shape} needs {VALID_SHAPES[obj.shape]} positive numbers, got {obj.size}"
                )
        if obj.source == "catalog" and not obj.class_name:
            raise ScenarioError(f"{where}.class_name: a catalog object needs a class name")
        if obj.source == "custom" and not obj.path:
            raise ScenarioError(f"{where}.path: a custom object needs the folder holding object.yaml")
        if obj.mass <= 0:
            raise ScenarioError(f"{where}.mass: must be positive, got {obj.mass}")
    _check_model_files(scenario, path)
    if "wrist" not in scenario.cameras:
        raise ScenarioError(f"{path}: cameras: a camera named 'wrist' is required (the eye-in-hand camera)")
    if len(scenario.robot.home_q) != 7:
        raise ScenarioError(f"{path}: robot.home_q: needs 7 joint positions, got {len(scenario.robot.home_q)}")
    if not 20.0 <= scenario.robot.grip_force <= 235.0:
        raise ScenarioError(f"{path}: robot.grip_force: {scenario.robot.grip_force} N is outside 20-235 N")
    robot = scenario.robot
    if robot.light_grip_force and not 20.0 <= robot.light_grip_force <= robot.grip_force:
        raise ScenarioError(
            f"{path}: robot.light_grip_force: {robot.light_grip_force} N must be 0 (off) or lie in 20 N to "
            f"robot.grip_force ({robot.grip_force} N)"
        )
    for key in ("full_grip_torque", "nominal_density"):
        if getattr(robot, key) <= 0:
            raise ScenarioError(f"{path}: robot.{key}: must be positive, got {getattr(robot, key)}")
    try:
        scenario.sampler.check()
    except FgDrakeError as error:
        raise ScenarioError(f"{path}: {error}") from None
    if scenario.tog is not None:
        check_tog_config(scenario.tog, f"{path}: tog")
    for index, manipulation in enumerate(scenario.manipulation):
        check_config(manipulation, f"{path}: manipulation[{index}]")
    if scenario.trials.count < 1:
        raise ScenarioError(f"{path}: trials.count: must be at least 1, got {scenario.trials.count}")
    if scenario.trials.trials_per_process < 0:
        raise ScenarioError(f"{path}: trials.trials_per_process: must be 0 (no recycling) or more, "
                            f"got {scenario.trials.trials_per_process}")
    if not 1 <= scenario.trials.objects_per_trial <= len(scenario.objects):
        raise ScenarioError(
            f"{path}: trials.objects_per_trial: {scenario.trials.objects_per_trial} must be between 1 and the "
            f"number of objects ({len(scenario.objects)})"
        )


def _check_model_files(scenario: Scenario, path: Path | str) -> None:
    """Every add_model file resolves to an existing file, so a typo is caught at load time, by name."""
    from pydrake.multibody.parsing import PackageMap

    from fg_drake.paths import models_dir

    packages = PackageMap()
    packages.AddPackageXml(str(models_dir() / "package.xml"))
    for index, directive in enumerate(scenario.directives):
        if directive.add_model is None:
            continue
        url = directive.add_model.file
        try:
            resolved = packages.ResolveUrl(url) if "://" in url else url
        except RuntimeError as error:
            raise ScenarioError(f"{path}: directives[{index}].add_model.file: {url}: {error}") from None
        if not Path(resolved).is_file():
            raise ScenarioError(f"{path}: directives[{index}].add_model.file: no model file at {url}")


# --- key checking -------------------------------------------------------------------------------------------

def schema_fields(schema: type) -> dict[str, object] | None:
    """Field name -> type for our dataclasses and pydrake's bound structs; None for anything else."""
    if dc.is_dataclass(schema):
        hints = typing.get_type_hints(schema)
        return {f.name: hints[f.name] for f in dc.fields(schema)}
    if hasattr(schema, "__fields__"):
        return {f.name: f.type for f in schema.__fields__}
    return None


def _check_node(node: yaml.Node, schema: object, key_path: str, path: Path) -> None:
    """Walk the YAML node tree beside the schema: unknown keys and scalars of the wrong type are errors."""
    line = node.start_mark.line + 1
    where = f"{path}:{line}: {key_path or 'top level'}"
    origin = typing.get_origin(schema)
    args = typing.get_args(schema)
    if origin in (typing.Union, types.UnionType):
        options = [a for a in args if a is not type(None)]
        if len(options) == 1:
            _check_node(node, options[0], key_path, path)
        return  # variants are tagged (!FovDegrees ...); pydrake checks them
    if origin is list:
        if not isinstance(node, yaml.SequenceNode):
            raise ScenarioError(f"{where}: expected a list")
        for i, item in enumerate(node.value):
            _check_node(item, args[0], f"{key_path}[{i}]", path)
        return
    if origin is dict:
        if not isinstance(node, yaml.MappingNode):
            raise ScenarioError(f"{where}: expected a mapping")
        for key_node, value_node in node.value:
            _check_node(value_node, args[1], f"{key_path}.{key_node.value}", path)
        return
    if schema in (int, float, str, bool):
        _check_scalar(node, schema, where)
        return
    if schema is Transform:
        return  # pydrake checks transforms (tagged rotations)
    fields = schema_fields(schema)  # type: ignore[arg-type]
    if fields is None:
        return
    if not isinstance(node, yaml.MappingNode):
        raise ScenarioError(f"{where}: expected a mapping with keys {', '.join(fields)}")
    for key_node, value_node in node.value:
        name = key_node.value
        child = f"{key_path}.{name}" if key_path else name
        if name not in fields:
            known = ", ".join(fields)
            raise ScenarioError(f"{path}:{key_node.start_mark.line + 1}: unknown key '{child}' (known: {known})")
        _check_node(value_node, fields[name], child, path)


def _check_scalar(node: yaml.Node, kind: type, where: str) -> None:
    if not isinstance(node, yaml.ScalarNode):
        raise ScenarioError(f"{where}: expected a {kind.__name__}")
    value = yaml.safe_load(node.value) if node.style is None else node.value
    ok = {
        bool: isinstance(value, bool),
        int: isinstance(value, int) and not isinstance(value, bool),
        float: isinstance(value, (int, float)) and not isinstance(value, bool),
        str: True,
    }[kind]
    if not ok:
        raise ScenarioError(f"{where}: expected a {kind.__name__}, got '{node.value}'")
