# urdf/fivebar_obstacle.yaml: the tip at (1.2, 1.5), right of the post.
# The motors are given; the elbows are a guess that picks the assembly (completed by mech.complete).
values:
  A1: 1.4585
  A2: 0.5251
guess:
  C1: -1.023
  C2: 1.6333
