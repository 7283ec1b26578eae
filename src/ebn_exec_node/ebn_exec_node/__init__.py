"""ebn_exec_node: a thin ROS 2 layer over ebn_core."""
