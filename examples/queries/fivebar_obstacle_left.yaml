# urdf/fivebar_obstacle.yaml: the tip at (-0.2, 1.5), left of the post.
# The motors are given; the elbows are a guess that picks the assembly (completed by mech.complete).
values:
  A1: 2.6165
  A2: 1.6831
guess:
  C1: -1.6333
  C2: 1.023
