"""User-facing errors: the CLI prints them as one line and exits with code 2."""


class FgDrakeError(Exception):
    """An error the user can fix (bad scenario, missing file, unknown class). The message names what is wrong."""


class ScenarioError(FgDrakeError):
    """A scenario file that cannot be loaded: the message names the file and the key."""


class PhysicsDiverged(RuntimeError):
    """The simulation's state became non-finite: a trial outcome (the trial fails at its stage), not a user error.

    Raised from inside the simulator's step, before Drake's own check would abort the whole process.
    """
