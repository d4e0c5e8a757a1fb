"""The real ``overtAttention`` node with one fault injected by the test: location mode's step hangs.

Run by ``test_node_hang.py`` as ``python hanging_node.py FLAG_FILE [ROS args...]``. While the file
``FLAG_FILE`` exists, every step of the location mode blocks (a tick that really hangs, holding
the tick lock); when the file is removed, the blocked step goes on. Nothing else is changed: the
node is the installed one, started through its own command-line entry point.
"""

import os
import sys
import time

from overt_attention.cli import main
from overt_attention.modes.registry import MODE_TABLE
from overt_attention.types import ModeName

FLAG = sys.argv[1]
LOCATION = MODE_TABLE[ModeName.LOCATION]
real_step = LOCATION.step


def hanging_step(self, percepts, now_s):
    if os.path.exists(FLAG):
        print(f"hang {time.monotonic():.3f}", flush=True)
        while os.path.exists(FLAG):
            time.sleep(0.01)
        print(f"hang over {time.monotonic():.3f}", flush=True)
    return real_step(self, percepts, now_s)


LOCATION.step = hanging_step

if __name__ == "__main__":
    sys.exit(main(["node", *sys.argv[2:]]))
