"""emulator: the offline stand-in for the robot, the finger and the camera.

It imports nothing from the notebooks, and cracklib imports nothing from it.

Modules
-------
surfaces
    Procedural crack geometry and its rendering (tiles).
"""
