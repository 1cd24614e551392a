"""A Drake Parser that knows fg_drake's model package, so ``package://fg_drake/...`` URLs resolve anywhere.

The package is the models folder (models/package.xml), found through fg_drake.paths.models_dir() whether
fg_drake runs from a checkout or an installed wheel. Every model fg_drake ships, meshes included, lives in it.
"""

from __future__ import annotations

from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant
from pydrake.planning import RobotDiagramBuilder
from pydrake.systems.framework import DiagramBuilder

from fg_drake.paths import models_dir

PACKAGE_NAME = "fg_drake"


def make_parser(plant_or_builder: MultibodyPlant | DiagramBuilder | RobotDiagramBuilder) -> Parser:
    """A Parser for ``plant_or_builder`` with the ``fg_drake`` package registered.

    A DiagramBuilder must already hold the plant and scene graph (as AddMultibodyPlant leaves them); for a
    RobotDiagramBuilder the builder's own parser is returned, so calling this twice is harmless.
    """
    if isinstance(plant_or_builder, RobotDiagramBuilder):
        parser = plant_or_builder.parser()
    elif isinstance(plant_or_builder, DiagramBuilder):
        parser = Parser(builder=plant_or_builder)
    else:
        parser = Parser(plant=plant_or_builder)
    if not parser.package_map().Contains(PACKAGE_NAME):
        parser.package_map().AddPackageXml(str(models_dir() / "package.xml"))
    return parser
