# Parameters of `ros2 run ebn_teach_node teacher` (the scripted teacher).
teacher:
  ros__parameters:
    seed: 0                 # situation i is taught with teacher_seed(seed, i)
    resources: 1
    enable_button: 0
    axis_linear.x: 1
    axis_angular.yaw: 0
    start_button: -1        # >= 0: press it at each situation's first step (a session's start)
