"""The force to close with, chosen per grasp from what the camera saw of the object.

Two failures pull the grip force in opposite directions (docs/results.md, "A grip force per grasp"):

- a heavy tool held far from its centre of mass (a rolling pin by one handle, a saucepan by its handle) pivots
  about the fingers' closing axis as the hand rises, its far end left on the table, unless squeezed hard;
- a light, thin handle (a peeler, a tablespoon) squeezed hard turns between the compliant pads towards its
  narrowest section, where the pads' squeeze does the least work, and slips out.

So the gripper closes with the light force unless the object's weight, as the wrist camera saw it, would twist
it about the closing axis by more than a set torque. The weight is a guess: every seen point stands for a solid
column down to the table (as the sampler's height map assumes), of a nominal density. Hollow objects (a pan, a
ladle's bowl) come out heavier than they are, so the guess errs towards the full force.
"""

import numpy as np

GRAVITY = 9.81  # m/s^2
COLUMN_CELL = 0.005  # m, side of the table-top grid cells the seen points are binned into


def gravity_torque(points: np.ndarray, X_WG: np.ndarray, table_z: float, density: float) -> float:
    """|torque| (N m) of the seen object's weight about the grasp's closing axis (x_G through its origin).

    ``points`` (N, 3) are the object's seen points in the world frame; each occupied cell of a ``COLUMN_CELL`` grid
    is a solid column from the table up to its highest point, at the cell's mean horizontal position."""
    if len(points) == 0:
        return 0.0
    cells, inverse = np.unique(np.floor(points[:, :2] / COLUMN_CELL).astype(np.int64), axis=0, return_inverse=True)
    inverse = inverse.reshape(-1)
    count = np.bincount(inverse, minlength=len(cells)).astype(float)
    top = np.full(len(cells), -np.inf)
    np.maximum.at(top, inverse, points[:, 2])
    height = np.maximum(top - table_z, 0.0)
    center = np.stack([np.bincount(inverse, points[:, k], len(cells)) / count for k in (0, 1)], axis=1)
    weight = density * COLUMN_CELL**2 * height * GRAVITY  # N per column
    lever = center - X_WG[:2, 3]
    # A downward force f at lever r gives r x (0, 0, -f) = (-r_y f, r_x f, 0): only the horizontal lever counts.
    torque = np.array([-(lever[:, 1] * weight).sum(), (lever[:, 0] * weight).sum(), 0.0])
    return float(abs(torque @ X_WG[:3, 0]))


def grip_force(light: float, full: float, torque: float, full_torque: float) -> float:
    """The force to close with: ``full`` where the estimated ``torque`` reaches ``full_torque`` (or no light force
    is set, ``light`` = 0), else ``light``."""
    return full if not light or torque >= full_torque else light
