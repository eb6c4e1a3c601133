# 3-RRR, paper Fig. 12 start: (-0.3, -0.9), theta = 0
# The platform pose is given; the legs' joint angles are a guess that picks the working
# mode +-- (sfplanner completes the configuration with mech.complete).
values:
  x: -0.3
  y: -0.9
  theta: 0.0
guess:
  A1: 2.8607
  C1: 2.3632
  A2: -1.6743
  C2: -1.5375
  A3: -1.4428
  C3: -0.9652
