# Goals of the striker (PROTOCOL_STRIKER.md: the ball's centre crosses x = 4.5 inside the posts).
# A network sees only its percepts, so the goal is what the robot perceives when it scores: the
# ball at its front (it is pushing it) and the goal's centre (4.75, 0) close ahead. The robot's
# centre is ~0.45 m from that centre when the ball crosses the line; the soft widths are about one
# step's worth of walking (30 mm) and turning (6 deg), times a few.
propositions:
  ball_at_robot:
    percept: ball.distance
    at_most: 300
    soft: 100
    description: the ball touches or nearly touches the robot's front (centre distance <= 300 mm)
  goal_near:
    percept: goal.distance
    at_most: 700
    soft: 150
    description: the goal's centre is within 700 mm (the ball is at the goal line)
goals:
  - name: score
    condition: [ball_at_robot, goal_near]
    importance: 1.0
    relevance: []
percepts: [ball.distance, ball.bearing, goal.distance, goal.bearing, goal_ball.angle]
