# 3-RRR, paper Fig. 11 goal: p_g = (1.4, 1.5), theta = 0
# The platform pose is given; the legs' joint angles are a guess that picks the working
# mode +++ (sfplanner completes the configuration with mech.complete).
values:
  x: 1.4
  y: 1.5
  theta: 0.0
guess:
  A1: 0.2201
  C1: 1.0311
  A2: 0.3468
  C2: 1.7608
  A3: -0.964
  C3: 2.345
