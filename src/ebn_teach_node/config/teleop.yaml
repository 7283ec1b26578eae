# Parameters of `ros2 run ebn_teach_node teleop` (the window).
teleop:
  ros__parameters:
    width: 800
    height: 800
    rate: 30.0
    resources: 1
    enable_button: 0
    axis_linear.x: 1
    axis_angular.yaw: 0
    start_button: 7            # the session's buttons the keys press: Enter, e, Backspace, r
    end_button: 6
    discard_button: 1
    rerecord_button: 3
    use_gamepad: true
    screenshot: ""
    screenshot_after: 10       # frames with the robot in view
    exit_after_screenshot: false
