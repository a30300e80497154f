"""The robot's model from Python: the UR5e's forward kinematics (robots/ur5e_rg2.urdf, the
simulator's own chain), for drawing the cue from a real robot's joint positions."""

import numpy as np

from axisbench import native


def tcp_pose(q):
    """The tool-centre point's pose in the base frame (4x4, metres) for the six arm joint
    positions q (rad, base to wrist 3), as the simulator computes it."""
    return native.load().tcp_pose(np.asarray(q, dtype=np.float64))
