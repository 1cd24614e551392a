"""What a manipulation trial does: the task, the tool, the receptacle and the primitive's parameters.

:class:`ManipulationConfig` holds plain typed fields so that pydrake's yaml loads it as the scenario's
``manipulation:`` section. :data:`TASKS` is the table of the paper's nine household tasks: which tools can do
each, which part of the tool the hand must hold (the task-compatible grasp) and which part does the work, and
which receptacle the task acts on. :func:`check_config` turns a tool that cannot do the task, or a missing or
wrong receptacle, into one FgDrakeError at load time.
"""


import dataclasses as dc
from pathlib import Path

from fg_drake.errors import FgDrakeError
from fg_drake.grasping.sampler import SamplerConfig

# Tools fg_drake builds itself (no catalog class has them): an articulated bottle and a squeeze bottle.
CAPPED_BOTTLE, SQUEEZE_BOTTLE = "capped bottle", "squeeze bottle"
OWN_TOOLS = (CAPPED_BOTTLE, SQUEEZE_BOTTLE)
RECEPTACLES = ("plate", "pot", "bowl", "nail block", "receiver", "mug")


@dc.dataclass(frozen=True)
class ToolUse:
    """How one tool class does a task: the parts to hold and the part that acts on the receptacle."""

    hold: tuple[str, ...]
    work: tuple[str, ...]


@dc.dataclass(frozen=True)
class TaskSpec:
    """One of the paper's manipulation tasks (Table: task, objects)."""

    title: str
    verb: str  # the TaskGrasp task the grasp is for (fg_drake.vocabulary.TASKS)
    tools: dict[str, ToolUse]
    receptacle: str  # "" when the tool is also the object acted on (bottle opening)
    beans_in: str = ""  # "receptacle", "tool" or "" (no beans)


_SPOONS = {
    "tablespoon": ToolUse(hold=("handle",), work=("bowl",)),
    "wooden spoon": ToolUse(hold=("handle",), work=("bowl",)),
}
_SCRUBBERS = {
    "scrub brush": ToolUse(hold=("block",), work=("bristles",)),
    "sponge": ToolUse(hold=("sponge",), work=("scrub_pad",)),
}

TASKS: dict[str, TaskSpec] = {
    "dish_washing": TaskSpec("Dish Washing", "scrub", _SCRUBBERS, "plate"),
    "bean_scooping": TaskSpec("Bean Scooping", "scoop", _SPOONS, "pot", beans_in="receptacle"),
    "nail_pounding": TaskSpec(
        "Nail Pounding", "pound", {"hammer": ToolUse(hold=("handle_end", "handle_neck"), work=("head",))}, "nail block"
    ),
    "knife_handover": TaskSpec(
        "Knife Handover", "handover", {"knife": ToolUse(hold=("blade_spine", "blade_edge"), work=("handle",))},
        "receiver",
    ),
    "bean_pouring": TaskSpec(
        "Bean Pouring", "pour", {"mug": ToolUse(hold=("handle",), work=("body",))}, "bowl", beans_in="tool"
    ),
    "bottle_opening": TaskSpec("Bottle Opening", "open", {CAPPED_BOTTLE: ToolUse(hold=("cap",), work=("cap",))}, ""),
    "ingredients_mixing": TaskSpec("Ingredients Mixing", "stir", _SPOONS, "pot", beans_in="receptacle"),
    "mug_cleaning": TaskSpec("Mug Cleaning", "clean", _SCRUBBERS, "mug"),
    "ketchup_squeezing": TaskSpec(
        "Ketchup Squeezing", "squeeze", {SQUEEZE_BOTTLE: ToolUse(hold=("body",), work=("nozzle",))}, "plate"
    ),
}


@dc.dataclass
class ManipulationConfig:
    """The scenario's ``manipulation:`` section. Lengths in m, forces in N, angles in degrees."""

    task: str = "bean_pouring"
    tool: str = "mug"  # a catalog class, or one of OWN_TOOLS
    tool_instance: int = -1  # catalog instance id; -1 draws one from the trial's seed
    receptacle: str = "bowl"  # one of RECEPTACLES, "" for bottle opening
    tool_xy: list[float] = dc.field(default_factory=lambda: [0.50, 0.15])  # tool placement on the table, W
    receptacle_xy: list[float] = dc.field(default_factory=lambda: [0.55, -0.12])
    tool_yaw_deg: float = 0.0  # tool's yaw on the table (a mug's handle toward the camera: 180)
    yaw_jitter_deg: float = 11.5  # uniform jitter of that yaw per trial
    tool_roll_deg: float = 0.0  # roll about the tool's x axis before the yaw (90 lays a bottle on its side)
    placement_jitter: float = 0.02  # m, uniform jitter of both placements per trial
    stand_height: float = 0.0  # m; > 0 rests the tool on two blocks under its ends, its underside this high
    stand_slot: float = 0.0  # m; > 0: the blocks hold the tool's section in slots this deep (a knife on its edge)
    # The grasp sampler for this task's trials, in place of the scenario's ``sampler:`` (keys as there; unset keys
    # take their defaults): a knife standing in its rack needs rim pinches that hold only the spine.
    sampler: SamplerConfig | None = None
    num_beans: int = 20
    bean_radius: float = 0.005
    min_sweep_length: float = 0.10  # cleaning / washing: contact path length on the target surface
    min_nail_depth: float = 0.005  # pounding
    min_cap_turn_deg: float = 180.0  # opening
    max_handover_angle_deg: float = 30.0  # handover: handle direction vs the direction to the receiver
    pour_tilt_deg: float = 125.0
    strikes: int = 3
    squeeze_force: float = 120.0  # N commanded while squeezing (the hold uses robot.grip_force)
    squeeze_seconds: float = 1.0


def task_spec(name: str) -> TaskSpec:
    """The task's table entry; an unknown name is an FgDrakeError listing the nine."""
    spec = TASKS.get(name)
    if spec is None:
        raise FgDrakeError(f"manipulation.task: '{name}' is not one of {', '.join(TASKS)}")
    return spec


def check_config(config: ManipulationConfig, where: str = "manipulation") -> TaskSpec:
    """Load-time check of a manipulation section: the tool can do the task and the receptacle is the right one."""
    spec = task_spec(config.task)
    if config.tool not in spec.tools:
        raise FgDrakeError(
            f"{where}.tool: a {config.tool or '(none)'} cannot do {config.task} "
            f"(tools that can: {', '.join(spec.tools)})"
        )
    if spec.receptacle and not config.receptacle:
        raise FgDrakeError(f"{where}.receptacle: {config.task} needs a {spec.receptacle}, none is given")
    if config.receptacle != spec.receptacle:
        needed = f"a {spec.receptacle}" if spec.receptacle else "no receptacle (leave it empty)"
        raise FgDrakeError(f"{where}.receptacle: '{config.receptacle}' does not fit {config.task}, it needs {needed}")
    for key in ("tool_xy", "receptacle_xy"):
        if len(getattr(config, key)) != 2:
            raise FgDrakeError(f"{where}.{key}: needs 2 numbers (x, y), got {getattr(config, key)}")
    if spec.beans_in and not 1 <= config.num_beans <= 60:
        raise FgDrakeError(f"{where}.num_beans: {config.num_beans} is outside 1-60")
    positive = ("bean_radius", "min_sweep_length", "min_nail_depth", "min_cap_turn_deg", "squeeze_seconds")
    for key in positive:
        if getattr(config, key) <= 0:
            raise FgDrakeError(f"{where}.{key}: must be positive, got {getattr(config, key)}")
    if not 0.0 <= config.stand_height <= 0.15:
        raise FgDrakeError(f"{where}.stand_height: {config.stand_height} m is outside 0-0.15 m")
    if not 0.0 <= config.stand_slot <= 0.05:
        raise FgDrakeError(f"{where}.stand_slot: {config.stand_slot} m is outside 0-0.05 m")
    if config.stand_slot > 0 and config.stand_height <= 0:
        raise FgDrakeError(f"{where}.stand_slot: the slots are cut in the stand's blocks; set stand_height > 0 too")
    if config.sampler is not None:
        try:
            config.sampler.check()
        except FgDrakeError as error:
            raise FgDrakeError(f"{where}.{error}") from None
    if config.strikes < 1:
        raise FgDrakeError(f"{where}.strikes: must be at least 1, got {config.strikes}")
    if not 20.0 <= config.squeeze_force <= 235.0:
        raise FgDrakeError(f"{where}.squeeze_force: {config.squeeze_force} N is outside the 2F-85's 20-235 N")
    return spec


@dc.dataclass
class _Section:
    manipulation: list[ManipulationConfig] = dc.field(default_factory=list)


def load_manipulation(path: str | Path) -> list[ManipulationConfig]:
    """The ``manipulation:`` list of a scenario file, each entry checked (until Scenario holds the section)."""
    import yaml
    from pydrake.common.yaml import yaml_load_typed

    path = Path(path)
    if not path.is_file():
        raise FgDrakeError(f"{path}: scenario file not found")
    data = yaml.safe_load(path.read_text()) or {}
    if not data.get("manipulation"):
        raise FgDrakeError(f"{path}: manipulation: the section is missing or empty")
    try:
        section = yaml_load_typed(schema=_Section, data=yaml.safe_dump({"manipulation": data["manipulation"]}))
    except (RuntimeError, ValueError, TypeError) as error:
        raise FgDrakeError(f"{path}: manipulation: {error}") from None
    for index, config in enumerate(section.manipulation):
        check_config(config, f"{path}: manipulation[{index}]")
    return section.manipulation
