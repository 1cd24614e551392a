"""fg_drake: task-oriented grasping (FoundationGrasp) on a simulated Kinova Gen3 + Robotiq 2F-85 in Drake."""

__version__ = "0.1.0"
