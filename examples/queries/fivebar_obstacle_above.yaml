# urdf/fivebar_obstacle.yaml: the tip at (0.5, 2.0), above the post (the post inside the closed loop).
# The motors are given; the elbows are a guess that picks the assembly (completed by mech.complete).
values:
  A1: 1.718
  A2: 1.4235
guess:
  C1: -0.7164
  C2: 0.7164
