# RoboCup middle-size league field, metres (MSL rules: 18 x 12 m playing field, 0.125 m lines).
# Origin at the centre spot; x towards the yellow goal, y to the left of that direction.
# Read by the synthetic field (linux_side/sim) and by anything that needs the field's layout.
field:
  length: 18.0              # between the goal lines (outer edges)
  width: 12.0               # between the side lines (outer edges)
  line_width: 0.125
  centre_circle_radius: 2.0 # to the outer edge of the circle line
  goal_area_depth: 0.75     # from the goal line into the field
  goal_area_width: 3.5
  penalty_area_depth: 2.25
  penalty_area_width: 6.5
  corner_arc_radius: 0.75
  margin: 1.0               # green carpet beyond the outer lines
goals:
  width: 2.0                # inner width between the posts
  height: 1.0
  depth: 0.5
  blue_side: negative_x     # the blue goal is at x = -length/2, the yellow one at +length/2
corner_posts:
  radius: 0.0625
  height: 1.0
  offset: 0.5               # outside each corner, along x and y
ball:
  radius: 0.11
