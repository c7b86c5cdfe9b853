"""The objects' mesh resolution rule (objects.mesh_resolution_m) against hand-worked numbers."""

import pytest

from tactile_drake.world.materials import LIBRARY
from tactile_drake.world.objects import FINEST_OBJECT_MESH_RESOLUTION_M, OBJECT_MESH_RESOLUTION_M, mesh_resolution_m

WOOD = LIBRARY["wood"].stiffness_n_per_m  # 8562.9 N/m: 3 N press a face in 0.35035 mm


def test_a_stiff_post_gets_facets_no_wider_than_its_contact_patch():
    # The probe's wooden post, r = 0.04 m: r / 8 = 5 mm, the patch's half-width sqrt(2 r delta)
    # = sqrt(2.8028e-5) = 5.294 mm, the wider; its facets sag h^2 / (8 r) = 0.0876 mm = delta / 4.
    assert mesh_resolution_m("cylinder", [0.04, 0.10], WOOD) == pytest.approx(5.294e-3, abs=1e-6)
    # Rubber, 7223.9 N/m (0.41529 mm): sqrt(2 * 0.04 * 4.1529e-4) = 5.764 mm.
    assert mesh_resolution_m("cylinder", [0.04, 0.10], LIBRARY["rubber"].stiffness_n_per_m) == pytest.approx(5.764e-3, abs=1e-6)


def test_a_large_radius_takes_facets_of_an_eighth_of_a_radian():
    # The log 30 % smaller, r = 0.063 m: r / 8 = 7.875 mm against a 6.64 mm patch.
    assert mesh_resolution_m("cylinder", [0.063, 0.10], WOOD) == pytest.approx(7.875e-3, abs=1e-9)
    assert mesh_resolution_m("sphere", [0.063], WOOD) == pytest.approx(7.875e-3, abs=1e-9)
    # The main demo's log, r = 0.09 m: 11.25 mm, kept to the coarsest hint.
    assert mesh_resolution_m("cylinder", [0.09, 0.10], WOOD) == OBJECT_MESH_RESOLUTION_M


def test_soft_objects_and_boxes_get_the_coarsest_hint_and_thin_metal_the_finest():
    # Sponge, 282.04 N/m: 3 N press in 10.6 mm, a 29 mm patch even on the post.
    assert mesh_resolution_m("cylinder", [0.04, 0.10], LIBRARY["sponge"].stiffness_n_per_m) == OBJECT_MESH_RESOLUTION_M
    assert mesh_resolution_m("box", [0.1, 0.1, 0.1], WOOD) == OBJECT_MESH_RESOLUTION_M
    # Aluminium presses in 1.5 um, and the upper arm's log (r = 0.03 m) takes r / 8 = 3.75 mm:
    # the finest hint, not a sub-millimetre mesh.
    assert mesh_resolution_m("cylinder", [0.03, 0.10], LIBRARY["aluminium"].stiffness_n_per_m) == FINEST_OBJECT_MESH_RESOLUTION_M
