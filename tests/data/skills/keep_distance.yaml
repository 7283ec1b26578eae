# A small valid skill file that the tests mutate (not shipped).
format: ebn-skill
version: 1
name: keep_distance
percepts:
  marker.distance:
    topic: /marker
    type: geometry_msgs/msg/PointStamped
    extractor: distance
    units: mm
    frame: base_link
  marker.bearing:
    topic: /marker
    type: geometry_msgs/PointStamped
    extractor: bearing
    units: deg
    frame: base_link
  wall.range:
    topic: /scan
    type: sensor_msgs/msg/LaserScan
    extractor: min_range
    units: mm
    absent: 10000
    parameters:
      sector_deg:
      - -90
      - 90
derived:
  marker.error:
    operation: difference
    of:
    - marker.distance
    - wall.range
    units: mm
  marker.offset:
    operation: absolute
    of:
    - marker.bearing
    units: deg
step:
  match: exact
resources:
  base: 1
actions:
  forward:
    twist:
      linear.x: 0.5
    resources:
    - base
  back:
    twist:
      linear.x: -0.5
    resources:
      base: 1
  left:
    twist:
      angular.z: 1.0
    resources:
    - base
gamepad:
  joy:
    axes: 4
    buttons: 6
  enable_button: 4
  axis_linear.x: 1
  axis_angular.yaw: 0
  scale_linear.x: 0.5
goals:
  propositions:
    near:
      percept: marker.distance
      between:
      - 900
      - 1100
      soft: 100
  goals:
  - name: keep_distance
    condition:
    - near
    importance: 1.0
