"""Task-oriented manipulation: the paper's nine household tasks as scenes, primitives and physical checks."""

from fg_drake.manipulation.config import TASKS, ManipulationConfig, check_config, load_manipulation
from fg_drake.manipulation.primitives import Segment, plan_primitive

__all__ = ["TASKS", "ManipulationConfig", "Segment", "check_config", "load_manipulation", "plan_primitive"]
