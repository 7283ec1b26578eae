"""ebn_teach_node: a thin ROS 2 layer over ebn_core."""

import os

# pygame prints a two-line banner on import; a node's output should be its own (and an error exactly one line)
os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")
