# 3-RRR, paper Fig. 11 start: p_s = (0.4, -0.6), theta = 0
# The platform pose is given; the legs' joint angles are a guess that picks the working
# mode +++ (sfplanner completes the configuration with mech.complete).
values:
  x: 0.4
  y: -0.6
  theta: 0.0
guess:
  A1: -2.7649
  C1: 2.5921
  A2: 2.2976
  C2: 2.3514
  A3: -2.6727
  C3: 1.6618
