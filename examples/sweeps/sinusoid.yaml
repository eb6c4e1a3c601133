# sfplanner sweep examples/sweeps/sinusoid.yaml -o sinusoid-sweep.json
# The paper's Sec. IV-A sinusoid, Phi = q1 - sigma cos(omega (q2^2 + q3^2)), at two amplitudes sigma
# (a design parameter: sfplanner.paper.sinusoid(sigma, omega)) and three clearances b_max, on the
# paper's query (Fig. 8).
mechanism: sinusoid
params:
  sigma: [0.5, 0.45]
queries:
  - {paper: sinusoid}          # its options (b_max 12, r 0.25, epsilon 0.25) are the defaults
grid:
  b_max: [12, 20, 40]
options:
  r: 0.5
