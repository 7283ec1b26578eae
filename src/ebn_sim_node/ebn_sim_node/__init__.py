"""ebn_sim_node: a thin ROS 2 layer over ebn_core."""
