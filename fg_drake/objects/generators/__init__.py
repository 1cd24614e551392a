"""Class generators, one module per family; :data:`ALL_CLASSES` is what the catalog registers."""

from fg_drake.objects.generators import cleaning, containers, cookware, drinkware, tools, utensils
from fg_drake.objects.generators.base import ClassInfo

ALL_CLASSES: tuple[ClassInfo, ...] = (*drinkware.CLASSES, *containers.CLASSES, *cookware.CLASSES, *utensils.CLASSES, *tools.CLASSES,
                                     *cleaning.CLASSES)
