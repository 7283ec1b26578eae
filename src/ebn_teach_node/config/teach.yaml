# Parameters of `ros2 run ebn_teach_node teach` (teleop_twist_joy's names for the stick).
teach:
  ros__parameters:
    skill: ""                   # a skill file or shipped skill: its topics, gamepad and actions ("": the paper's)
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
    session: false              # true: a teaching session (a person: start, end, discard, re-record)
    demonstrations: 0           # session: how many to keep (0: no limit)
    start_button: 7             # Start: begin the demonstration (teleop window: Enter)
    end_button: 6               # Back: end it now (window: e)
    discard_button: 1           # B: throw the last one away, into discarded/ (window: Backspace)
    rerecord_button: 3          # Y: throw it away and do its situation again (window: r)
    joy_timeout: 0.5            # s without /joy: the robot stops, an open demonstration is interrupted
    corrections: false          # true: the executor drives (remapped to /nav_vel), the deadman takes over
