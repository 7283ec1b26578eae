# Goals of the skill "avoid obstacle" (PROTOCOL.md: reached when obstacle.distance > 500, the gap
# between robot and obstacle surfaces). The goal is relevant only while an obstacle is that near:
# its relevance is "not obstacle_clear", so once the robot is clear the goal stops pulling and,
# combined with go_to_ball (experiment 3), leaves the robot to the other goal.
propositions:
  obstacle_clear:
    percept: obstacle.distance
    at_least: 500
    soft: 100
    description: the nearest obstacle is more than 500 mm away (gap)
goals:
  - name: avoid_obstacle
    condition: [obstacle_clear]
    importance: 1.0
    relevance: [not obstacle_clear]
# The skill depends on the obstacle only. In experiment 2 the ball lies straight behind the
# obstacle, so without this the tree may as well learn "turn away from the ball" (the two bearings
# are almost equal in every demonstration), which fails once obstacles and ball part (experiment 3).
percepts: [obstacle.distance, obstacle.bearing]
