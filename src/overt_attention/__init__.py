"""overt-attention: the attention subsystem of the Pepper social robot (CSSR4Africa D5.3).

The core (configuration, geometry, saliency, attention memory, modes, motion planning) is plain
Python and numpy; only :mod:`overt_attention.ros` imports ROS.
"""

from pkgutil import extend_path

# The generated message classes (``overt_attention.msg``, ``overt_attention.srv``) live in the
# build folder, in a second portion of this package, as in a catkin workspace.
__path__ = extend_path(__path__, __name__)

__version__ = "0.1.0"
