# Touch on any arm, measured: random contacts on the Franka Panda's links 3-7 (the model file of the
# example-robot-data package: pip install "tactile-drake[panda]"), one push a run. Each push's
# line runs through a point inside the link (its collision primitives' middle) along a random
# direction, and meets the link where it enters its surface; pushers of every material, driven
# 6-40 mm past the surface by a position loop of 300-9000 N/m (held against the arm, an object
# that stiff in series with its sphere), and the observer's model (each link's mass and centre of
# mass, alternately over and under) exact or 5 % off. Where the arm fixes the contact's point, it
# presses 4 mm back into it and measures its stiffness. The report tables, by link and model
# error, the contacts detected, the link named, the point's and the force's errors, the candidate
# sets of the links that have too few joints before them to fix a point, and the stiffness.
# A line whose pusher would park in the arm is refused before the run and counted apart.
#   tactile-drake sweep examples/sweeps/panda_isolation.yaml --out out/sweeps/panda_isolation --workers 2
#   tactile-drake sweep-report out/sweeps/panda_isolation
base: ../scenarios/panda_contact_isolation.yaml
set:
  duration_s: 3.1
  isolation.press_back_m: 0.004
  isolation.pushes:   # after a second's hold: the held arm's tare is armed
    - {link: panda_link4, point_m: [0.0, 0.0, 0.0], direction: [1.0, 0.0, 0.0], start_s: 1.0, duration_s: 2.0, press_m: 0.03}
points:
  - {isolation.pushes.0.link: panda_link3, isolation.pushes.0.point_m: [0.0, 0.0, -0.145], isolation.model_mass_error: [0.0, -0.0, 0.0, -0.0, 0.0, -0.0, 0.0], isolation.model_com_error: [-0.0, 0.0, -0.0, 0.0, -0.0, 0.0, -0.0]}
  - {isolation.pushes.0.link: panda_link4, isolation.pushes.0.point_m: [0.0, 0.0, 0.0], isolation.model_mass_error: [0.0, -0.0, 0.0, -0.0, 0.0, -0.0, 0.0], isolation.model_com_error: [-0.0, 0.0, -0.0, 0.0, -0.0, 0.0, -0.0]}
  - {isolation.pushes.0.link: panda_link5, isolation.pushes.0.point_m: [0.0, 0.025, -0.216], isolation.model_mass_error: [0.0, -0.0, 0.0, -0.0, 0.0, -0.0, 0.0], isolation.model_com_error: [-0.0, 0.0, -0.0, 0.0, -0.0, 0.0, -0.0]}
  - {isolation.pushes.0.link: panda_link6, isolation.pushes.0.point_m: [0.0, 0.0, -0.03], isolation.model_mass_error: [0.0, -0.0, 0.0, -0.0, 0.0, -0.0, 0.0], isolation.model_com_error: [-0.0, 0.0, -0.0, 0.0, -0.0, 0.0, -0.0]}
  - {isolation.pushes.0.link: panda_link7, isolation.pushes.0.point_m: [0.0, 0.0, 0.05], isolation.model_mass_error: [0.0, -0.0, 0.0, -0.0, 0.0, -0.0, 0.0], isolation.model_com_error: [-0.0, 0.0, -0.0, 0.0, -0.0, 0.0, -0.0]}
  - {isolation.pushes.0.link: panda_link3, isolation.pushes.0.point_m: [0.0, 0.0, -0.145], isolation.model_mass_error: [0.05, -0.05, 0.05, -0.05, 0.05, -0.05, 0.05], isolation.model_com_error: [-0.05, 0.05, -0.05, 0.05, -0.05, 0.05, -0.05]}
  - {isolation.pushes.0.link: panda_link4, isolation.pushes.0.point_m: [0.0, 0.0, 0.0], isolation.model_mass_error: [0.05, -0.05, 0.05, -0.05, 0.05, -0.05, 0.05], isolation.model_com_error: [-0.05, 0.05, -0.05, 0.05, -0.05, 0.05, -0.05]}
  - {isolation.pushes.0.link: panda_link5, isolation.pushes.0.point_m: [0.0, 0.025, -0.216], isolation.model_mass_error: [0.05, -0.05, 0.05, -0.05, 0.05, -0.05, 0.05], isolation.model_com_error: [-0.05, 0.05, -0.05, 0.05, -0.05, 0.05, -0.05]}
  - {isolation.pushes.0.link: panda_link6, isolation.pushes.0.point_m: [0.0, 0.0, -0.03], isolation.model_mass_error: [0.05, -0.05, 0.05, -0.05, 0.05, -0.05, 0.05], isolation.model_com_error: [-0.05, 0.05, -0.05, 0.05, -0.05, 0.05, -0.05]}
  - {isolation.pushes.0.link: panda_link7, isolation.pushes.0.point_m: [0.0, 0.0, 0.05], isolation.model_mass_error: [0.05, -0.05, 0.05, -0.05, 0.05, -0.05, 0.05], isolation.model_com_error: [-0.05, 0.05, -0.05, 0.05, -0.05, 0.05, -0.05]}
random:
  count: 12
  seed: 27
  fields:
    isolation.pushes.0.direction.0: {uniform: [-1.0, 1.0]}
    isolation.pushes.0.direction.1: {uniform: [-1.0, 1.0]}
    isolation.pushes.0.direction.2: {uniform: [-1.0, 1.0]}
    isolation.pushes.0.press_m: {uniform: [0.006, 0.04]}
    isolation.pushes.0.stiffness_n_per_m: {log_uniform: [300.0, 9000.0]}
    isolation.pushes.0.material: {choice: [sponge, rubber_sponge, rubber, wood, aluminium]}
success:
  contact_isolation_success: {equals: true}
