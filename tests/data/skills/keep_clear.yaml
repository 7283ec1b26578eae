# A skill no shipped code knows (docs/new_skill.md's): a laser scan, and actions on linear.y and a
# negative linear.x. Used by the tests of the whole chain (not shipped).
format: ebn-skill
version: 1
name: keep_clear
percepts:
  front.range:
    topic: /scan
    type: sensor_msgs/msg/LaserScan
    extractor: min_range
    units: m
    frame: base_link
    parameters: {sector_deg: [-60, 60]}
    absent: 5.0
  front.bearing:
    topic: /scan
    type: sensor_msgs/msg/LaserScan
    extractor: min_range_bearing
    units: deg
    frame: base_link
    parameters: {sector_deg: [-60, 60]}
    absent: 0
  clearance:
    topic: /scan
    type: sensor_msgs/msg/LaserScan
    extractor: min_range
    units: m
    frame: base_link
    absent: 5.0
step: {match: exact}
resources: {legs: 1}
actions:
  back_up: {twist: {linear.x: -1.0}, resources: [legs]}
  strafe_left: {twist: {linear.y: 1.0}, resources: [legs]}
  strafe_right: {twist: {linear.y: -1.0}, resources: [legs]}
gamepad:
  joy: {axes: 6, buttons: 11}
  enable_button: 0
  axis_linear.x: 1
  scale_linear.x: 1.0
  axis_linear.y: 0
  scale_linear.y: 1.0
goals:
  propositions:
    clear: {percept: clearance, at_least: 0.7, soft: 0.05}
  goals:
    - {name: keep_clear, condition: [clear], importance: 1.0}
