# An expert's discretization of the striker's percepts (PROTOCOL_STRIKER.md): the cut points a
# person who knows the teacher's rules would choose. Interval i holds cuts[i-1] < x <= cuts[i].
percepts:
  ball.distance:
    # touching (robot r 0.15 + ball r 0.05 = 200 mm, pushing), at P (0.35 m behind the ball: within
    # 500), near (a turn matters), far.
    cuts: [250, 500, 1000]
    names: [ball_touching, ball_at_p, ball_near, ball_far]
    overlap: 40
  ball.bearing:
    # as the paper's expert: the tolerance range 9..20 and the two-resource limit 60
    cuts: [-60, -20, -9, 9, 20, 60]
    names: [ball_far_right, ball_right, ball_slightly_right, ball_ahead, ball_slightly_left, ball_left, ball_far_left]
    overlap: 4
  goal.distance:
    # at the goal line (the robot scores from ~450), close, the rest
    cuts: [700, 2000]
    names: [goal_at_line, goal_close, goal_far]
    overlap: 100
  goal.bearing:
    cuts: [-60, -20, -9, 9, 20, 60]
    names: [goal_far_right, goal_right, goal_slightly_right, goal_ahead, goal_slightly_left, goal_left, goal_far_left]
    overlap: 4
  goal_ball.angle:
    # behind the ball on its line (|angle| <= 10: push), roughly behind (10..30: align), beside
    # (30..90: go round), in front of the ball (beyond 90)
    cuts: [-90, -30, -10, 10, 30, 90]
    names: [line_far_right, line_right, line_slightly_right, on_line, line_slightly_left, line_left, line_far_left]
    overlap: 3
  obstacle.distance:
    # the teacher's avoidance gap 0.2 m, and 0.5 m
    cuts: [200, 500]
    names: [obstacle_close, obstacle_near, obstacle_far]
    overlap: 30
  obstacle.bearing:
    cuts: [-60, -30, 0, 30, 60]
    names: [obstacle_far_right, obstacle_right, obstacle_ahead_right, obstacle_ahead_left, obstacle_left, obstacle_far_left]
    overlap: 3
