# The striker of PROTOCOL_STRIKER.md (experiments 5 and 6) on the MuJoCo world's topics: the ball
# and the goal's centre (4.75, 0) as points in base_link, and one derived percept.
format: ebn-skill
version: 1
name: striker
description: get behind the ball, line it up with the goal, push it in
percepts:
  ball.distance: {topic: /ball, type: geometry_msgs/msg/PointStamped, extractor: distance, units: mm, frame: base_link}
  ball.bearing: {topic: /ball, type: geometry_msgs/msg/PointStamped, extractor: bearing, units: deg, frame: base_link}
  goal.distance: {topic: /goal, type: geometry_msgs/msg/PointStamped, extractor: distance, units: mm, frame: base_link}
  goal.bearing: {topic: /goal, type: geometry_msgs/msg/PointStamped, extractor: bearing, units: deg, frame: base_link}
derived:
  # The angle between the goal's and the ball's directions: near 0 when the robot stands behind
  # the ball on its line to the goal (push), large when it must first go round the ball. The
  # teacher's phase is a function of it; the four raw percepts show it only through a diagonal
  # in (ball.bearing, goal.bearing) that axis-parallel cuts approximate badly (measured in
  # docs/striker.md).
  goal_ball.angle: {operation: angle_difference, of: [goal.bearing, ball.bearing], units: deg}
  # The teacher's approach point P, 350 mm behind the ball on its line from the goal's centre:
  # its distance and bearing. The teacher walks to P, turns to the ball there and pushes; from the
  # raw percepts a tree can only approximate "toward P" by many axis-parallel cells, at whose
  # boundaries the learned network turned left and right for the rest of an episode (measured in
  # docs/striker.md).
  p.distance: {operation: beyond_distance, of: [ball.distance, ball.bearing, goal.distance, goal.bearing], by: 350, units: mm}
  p.bearing: {operation: beyond_bearing, of: [ball.distance, ball.bearing, goal.distance, goal.bearing], by: 350, units: deg}
step: {match: exact, rate_hz: 10}  # PROTOCOL_STRIKER.md: one command per 0.1 s, lockstep and real time
# walk = 0.3 m/s, turn = 60 deg/s (PROTOCOL_STRIKER.md); translation and rotation are the two resources.
resources: {translation: 1, rotation: 1}
actions:
  walk: {twist: {linear.x: 0.3}, resources: [translation]}
  turn_left: {twist: {angular.z: 1.0471975511965976}, resources: [rotation]}
  turn_right: {twist: {angular.z: -1.0471975511965976}, resources: [rotation]}
gamepad:
  joy: {axes: 6, buttons: 11}
  enable_button: 0
  require_enable_button: true
  axis_threshold: 0.5
  axis_linear.x: 1
  scale_linear.x: 0.3
  axis_angular.yaw: 0
  scale_angular.yaw: 1.0471975511965976
goals: striker
