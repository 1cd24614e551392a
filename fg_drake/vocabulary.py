"""The TaskGrasp vocabulary (56 tasks, 75 object classes) that catalog, knowledge and learning share.

Names are lower-case English with spaces ("pick up", "beer mug"); :func:`slug` gives the file-name form.
TaskGrasp's WordNet names with a qualifier become plain names: "fork (tiller)" is "tiller fork",
"scoop (litter)" is "litter scoop", "control" is "game controller", "roller (lint)" is "lint roller".
"""

from __future__ import annotations

TASKS: tuple[str, ...] = (
    "brush", "clean", "clip", "crush", "curl", "cut", "dig", "dispense", "drink", "dust", "flatten", "flip",
    "funnel", "grate", "grind", "hammer", "hang", "juice", "ladle", "lift", "lock", "mash", "mix", "open",
    "paint", "peel", "pick up", "plug in", "poke", "pound", "pour", "roll", "saute", "scoop", "scrape",
    "scratch", "screw", "scrub", "shake", "sharpen", "sift", "skewer", "skim", "slice", "spray", "squeegee",
    "squeeze", "stab", "stir", "straighten", "strain", "sweep", "tenderize", "till", "turn on", "handover",
)

CLASSES: tuple[str, ...] = (
    "atomizer", "backscratcher", "basket", "baster", "beer mug", "book", "bottle", "bottlebrush",
    "basting brush", "can opener", "cereal bowl", "charger", "clamp", "coat hanger", "coffee mug", "colander",
    "game controller", "cookie cutter", "cup", "dustcloth", "dustpan", "flashlight", "fork", "tiller fork",
    "frying pan", "funnel", "garlic press", "grater", "hair spray", "hammer", "keg", "knife", "ladle",
    "masher", "measuring cup", "mixing bowl", "mortar", "mug", "nozzle", "paint roller", "pancake turner",
    "peeler", "pepper mill", "pitcher", "reamer", "lint roller", "rolling pin", "saltshaker", "saucepan",
    "saucepot", "scissors", "litter scoop", "ice cream scoop", "scraper", "screwdriver", "scrub brush",
    "pasta server", "sieve", "sifter", "skimmer", "slicer", "spatula", "flat spatula", "sponge", "squeegee",
    "squeezer", "hair straightener", "strainer", "tablespoon", "tongs", "trowel", "vase", "watering can",
    "whisk", "wooden spoon",
)

assert len(TASKS) == 56 and len(set(TASKS)) == 56
assert len(CLASSES) == 75 and len(set(CLASSES)) == 75


def slug(name: str) -> str:
    """File-name form of a class or task name: "pick up" -> "pick_up"."""
    cleaned = name.strip().lower()
    if not cleaned:
        raise ValueError("empty class or task name")
    return "_".join(cleaned.replace("-", " ").split())
