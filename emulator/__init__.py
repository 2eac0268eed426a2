"""emulator: the offline stand-in for the robot, the finger and the camera.

It imports nothing from the notebooks, and cracklib imports nothing from it.
PyBullet runs in DIRECT mode; the robot is kinematic and the finger analytic
(the Panda colliding against a fine heightfield steps at ~86 steps/s).

Modules
-------
surfaces
    Tiles as height, albedo and compliant-cover maps with their ground truth;
    procedural cracks; tile poses in the world.
tiles
    The two tile sets (the paper's Panda tiles and variants; the 2020 rig's).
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
"""
