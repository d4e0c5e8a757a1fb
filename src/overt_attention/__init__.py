"""overt-attention: the attention subsystem of the Pepper social robot (CSSR4Africa D5.3).

The core (configuration, geometry, saliency, attention memory, modes, motion planning) is plain
Python and numpy; only :mod:`overt_attention.ros` imports ROS.
"""

__version__ = "0.1.0"
