# Parameters of `ros2 run ebn_teach_node teach` (teleop_twist_joy's names for the stick).
teach:
  ros__parameters:
    enable_button: 0            # the deadman: hold it to move
    require_enable_button: true
    axis_linear.x: 1            # left stick up/down: walk
    axis_angular.yaw: 0         # left stick left/right: turn
    axis_threshold: 0.5
    publish_stamped_twist: true # TwistStamped (false: Twist; then nothing is recorded)
    resources: 1
    stepping: lockstep          # lockstep | realtime
    record: true
    bag_dir: bags               # bags/<skill>/<situation>-t<seed>/
    teacher: scripted           # scripted | person
    teacher_seed: 0
