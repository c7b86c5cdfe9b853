"""A cramped case of tactile obstacle avoidance (seed 000 section IV, its list's case 2): the
target lies inside an open box, below the rim of its far wall. The forearm runs into the wall's
top, measures how stiff it is, slides over it at a constant force and down into the box, and
reaches the target between the walls without touching the near wall or the floor.

Runs examples/scenarios/reach_into_box.yaml unless another scenario is given; writes
out/avoidance/reach_into_box/{summary.json, log.npz, contour.png, force.png, avoidance.html}.
With --meshcat the run is also shown live (the URL is printed).
"""

from tactile_avoidance import main

if __name__ == "__main__":
    main("reach_into_box.yaml", __doc__)
