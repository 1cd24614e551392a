"""A frame's pose in the world from the plant's body poses: the station reports where its grasp frame is, as a
real robot's driver reports its tool pose, so perception can cut the hand out of the wrist camera's view."""

from __future__ import annotations

from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import Frame
from pydrake.systems.framework import LeafSystem


class FramePose(LeafSystem):
    """Input ``body_poses`` (the plant's); output ``pose``: X_WF of ``frame``, a frame fixed to one body."""

    def __init__(self, plant: MultibodyPlant, frame: Frame) -> None:
        super().__init__()
        self._body_index = int(frame.body().index())
        self._X_BF = frame.GetFixedPoseInBodyFrame()
        self.DeclareAbstractInputPort("body_poses", plant.get_body_poses_output_port().Allocate())
        self.DeclareAbstractOutputPort("pose", lambda: AbstractValue.Make(RigidTransform()), self._calc)

    def _calc(self, context, output) -> None:
        X_WB = self.get_input_port().Eval(context)[self._body_index]
        output.set_value(X_WB @ self._X_BF)
