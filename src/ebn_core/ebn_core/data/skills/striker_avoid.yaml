# The striker world's avoidance skill (PROTOCOL_STRIKER.md, experiment 6): turn away from the
# nearest standing robot while its gap is below 0.2 m and it lies within 60 deg ahead.
format: ebn-skill
version: 1
name: striker_avoid
description: turn away from a standing robot close ahead
percepts:
  ball.distance: {topic: /ball, type: geometry_msgs/msg/PointStamped, extractor: distance, units: mm, frame: base_link}
  ball.bearing: {topic: /ball, type: geometry_msgs/msg/PointStamped, extractor: bearing, units: deg, frame: base_link}
  goal.distance: {topic: /goal, type: geometry_msgs/msg/PointStamped, extractor: distance, units: mm, frame: base_link}
  goal.bearing: {topic: /goal, type: geometry_msgs/msg/PointStamped, extractor: bearing, units: deg, frame: base_link}
  obstacle.distance: {topic: /obstacles, type: geometry_msgs/msg/PoseArray, extractor: nearest_gap, units: mm, frame: base_link, parameters: {clearance: 300}, absent: 5000}
  obstacle.bearing: {topic: /obstacles, type: geometry_msgs/msg/PoseArray, extractor: nearest_bearing, units: deg, frame: base_link, absent: 0}
derived:
  # The angle between the goal's and the ball's directions: near 0 when the robot stands behind
  # the ball on its line to the goal (push), large when it must first go round the ball. The
  # teacher's phase is a function of it; the four raw percepts show it only through a diagonal
  # in (ball.bearing, goal.bearing) that axis-parallel cuts approximate badly (measured in
  # docs/striker.md).
  goal_ball.angle: {operation: angle_difference, of: [goal.bearing, ball.bearing], units: deg}
  # The striker's approach point P (skills/striker.yaml): the combined network of experiment 6
  # reads this skill's percepts, so it carries the striker's derived ones too.
  p.distance: {operation: beyond_distance, of: [ball.distance, ball.bearing, goal.distance, goal.bearing], by: 350, units: mm}
  p.bearing: {operation: beyond_bearing, of: [ball.distance, ball.bearing, goal.distance, goal.bearing], by: 350, units: deg}
  # How far a straight walk goes before the robot touches the nearest obstacle (the two radii sum
  # to 300 mm; 1e6 when the walk passes it): an obstacle on the way, in one percept (the gap and
  # the bearing, each alone, cannot say "walking now would hit it").
  obstacle.path: {operation: path_gap, of: [obstacle.distance, obstacle.bearing], by: 300, units: mm}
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
goals: striker_avoid
