"""Sliding along a table top (seed 000 section IV, Fig. 8): the forearm's rounded tip touches down
on a table, the elbow measures how stiff it is, and the tip slides along the top at a constant
force until the target's path leaves the table; the tip's surface points trace the top.

Runs examples/scenarios/table_top.yaml unless another scenario is given; writes
out/avoidance/table_top/{summary.json, log.npz, contour.png, force.png, avoidance.html}. With
--meshcat the run is also shown live (the URL is printed).
"""

from tactile_avoidance import main

if __name__ == "__main__":
    main("table_top.yaml", __doc__)
