# Goals of the striker world's avoidance skill (PROTOCOL_STRIKER.md): a demonstration ends once the
# nearest obstacle is more than 60 deg off the heading or its gap exceeds 1.0 m. Relevant only while
# an obstacle is close (gap below 0.2 m) and ahead (within 60 deg), the teacher's rule, so that,
# combined with the striker (experiment 6), it lets go. "Ahead" belongs in the relevance: the
# learned turn modules' preconditions are the gap and the obstacle's side only (no demonstration
# has an obstacle close beside or behind), so with the gap alone the goal kept pulling them with
# the obstacle close behind the robot (bearing +-180 deg), and the combined robot turned left and
# right on the spot for the rest of the episode (docs/striker.md, experiment 6).
propositions:
  obstacle_ahead:
    percept: obstacle.bearing
    between: [-60, 60]
    soft: 6
    description: the nearest obstacle lies within 60 deg of the heading
  obstacle_within_gap:
    percept: obstacle.distance
    at_most: 200
    soft: 30
    description: the nearest obstacle's gap is below 0.2 m (the teacher's avoidance distance)
goals:
  - name: avoid_obstacle
    condition: [not obstacle_ahead]
    importance: 1.0
    relevance: [obstacle_within_gap, obstacle_ahead]
percepts: [obstacle.distance, obstacle.bearing]
