# 3-RRR, paper Fig. 12 goal: (0.5, 1.9), theta = -pi/2
# The platform pose is given; the legs' joint angles are a guess that picks the working
# mode -+- (sfplanner completes the configuration with mech.complete).
values:
  x: 0.5
  y: 1.9
  theta: -1.5707963267948966
guess:
  A1: 2.0007
  C1: -1.1764
  A2: 2.1055
  C2: 1.1552
  A3: 0.5514
  C3: -2.4917
