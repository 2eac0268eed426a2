"""emulator: the offline stand-in for the robot, the finger and the camera.

It imports nothing from the notebooks or from cracklib's pipeline (it uses the
core's public types, validators and functions); cracklib's core imports nothing
from it, and the pipeline (``cracklib.pipeline.datasets``) runs it and stores what
it produces (``tests/test_layers.py`` holds these arrows).
PyBullet runs in DIRECT mode; the robot is kinematic and the finger analytic
(the Panda colliding against a fine heightfield steps at ~86 steps/s).

Modules
-------
surfaces
    Tiles as height, albedo and compliant-cover maps with their ground truth;
    procedural cracks; tile poses in the world.
tiles
    The two tile sets (the paper's Panda tiles and variants; the 2020 rig's).
relief
    The print's micro-relief under the fingertip (a random field finer than the maps).
world
    The PyBullet scene: table, textured tile with its heightfield, robot, camera.
panda
    The kinematic Franka Panda: IK to 0.1 mm, scans, travel, trajectories.
camera
    The camera above the tile: renders, pixel <-> world projection.
finger
    The fibre-optic finger: D1, D2, D3 and P from contact physics and optics
    (constants in ``finger.yaml``).
acquire
    Run plans and scans; build the labelled data sets of both setups.
rig
    The emulated rig the online loop drives (render, pixel -> world, execute).
scenes
    Random camera scenes with ground-truth crack boxes (the detector's data).
truth
    Ground truth as a skeleton sees it: the true crack graph, what a scan crosses.
audit
    The physical audit of real outputs; real against emulated: statistics, a
    two-sample test of the paper's features, spectra, profiles, what is locked
    to the track.
"""

import os as _os
import sys as _sys


def _import_pybullet_quietly() -> None:
    """Import pybullet with its C-level banner ("pybullet build time: ...") kept out.

    The banner goes to file descriptor 2, so an executed notebook shows it as a red
    stderr box in whichever cell first touches the emulator; it says nothing a
    reader needs. Both descriptors are pointed at the null device for the import.
    """
    if "pybullet" in _sys.modules:
        return
    try:
        for stream in (_sys.stdout, _sys.stderr):
            stream.flush()
        saved = [_os.dup(1), _os.dup(2)]
    except (AttributeError, OSError, ValueError):  # no real descriptors: nothing to keep clean
        import pybullet  # noqa: F401

        return
    null = _os.open(_os.devnull, _os.O_WRONLY)
    try:
        _os.dup2(null, 1)
        _os.dup2(null, 2)
        import pybullet  # noqa: F401
    finally:
        _os.dup2(saved[0], 1)
        _os.dup2(saved[1], 2)
        for fd in (*saved, null):
            _os.close(fd)


_import_pybullet_quietly()
