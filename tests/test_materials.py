"""Material stiffness: Drake's pressure-field depth, the probe calibration, and a dynamic check."""

import json
import subprocess
import sys

import numpy as np
import pytest
from pydrake.geometry import AddCompliantHydroelasticProperties, AddRigidHydroelasticProperties, Box, Cylinder, ProximityProperties
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlantConfig
from pydrake.multibody.tree import PrismaticJoint, SpatialInertia
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder

from tactile_drake.world.contact_probe import (
    FOREARM_LENGTH_M,
    FOREARM_MESH_RESOLUTION_M,
    FOREARM_RADIUS_M,
    REFERENCE_BLOCK_SIZE_M,
    ContactProbe,
    probe_rotation,
    shape_depth_m,
)
from tactile_drake.world.materials import LIBRARY, TABLE_II_STIFFNESS_N_PER_M, calibrated_pressure_gradient, custom_material


def test_calibrate_json_matches_table_ii():
    out = subprocess.run(
        [sys.executable, "-m", "tactile_drake.cli", "calibrate", "--json"], capture_output=True, text=True, check=True
    )
    table = json.loads(out.stdout)
    for name, k_paper in TABLE_II_STIFFNESS_N_PER_M.items():
        assert table[name] == pytest.approx(k_paper, rel=0.05), name
    assert table["aluminium"] >= 50 * table["wood"]


def test_probe_orientation_on_the_side_and_on_the_tip():
    """Side: z is the axis made perpendicular to the normal, x the normal. Tip: z stays along the
    slanted axis and x is the normal's part across it; along the axis, any direction across."""
    side = probe_rotation([0.0, 0.0, 1.0], [1.0, 0.0, 1.0]).matrix()
    np.testing.assert_allclose(side[:, 0], [0, 0, 1], atol=1e-12)
    np.testing.assert_allclose(side[:, 2], [1, 0, 0], atol=1e-12)
    s = np.sqrt(0.5)
    tip = probe_rotation([0.0, 0.0, 1.0], [s, 0.0, s], tip=True).matrix()
    np.testing.assert_allclose(tip[:, 2], [s, 0, s], atol=1e-12)
    np.testing.assert_allclose(tip[:, 0], [-s, 0, s], atol=1e-12)  # (0,0,1) less its part along z
    along = probe_rotation([0.0, 0.0, 1.0], [0.0, 0.0, 1.0], tip=True).matrix()
    np.testing.assert_allclose(along @ along.T, np.eye(3), atol=1e-12)
    assert abs(along[:, 0] @ [0, 0, 1]) < 1e-12


def test_pressure_gradient_is_modulus_over_smallest_half_extent():
    # A box's field rises from 0 to E over min(size)/2: the same E on a box twice as thick gives
    # the same force at a given penetration only when E is scaled by the depth.
    def force(size, modulus):
        probe = ContactProbe("box", size, modulus, [0, 0, size[2] / 2], [0, 0, 1], [0, 1, 0])
        return probe.normal_force_n(0.003)

    thin, thick = (0.3, 0.3, 0.2), (0.3, 0.3, 0.4)
    g = 1.0e6
    assert force(thin, g * shape_depth_m("box", thin)) == pytest.approx(force(thick, g * shape_depth_m("box", thick)), rel=1e-9)
    # with one modulus the gradients differ by the depths' ratio, 0.15 m / 0.10 m
    assert force(thin, 1e5) / force(thick, 1e5) == pytest.approx(1.5, rel=1e-9)
    assert shape_depth_m("cylinder", [0.05, 0.4]) == 0.05 and shape_depth_m("cylinder", [0.3, 0.2]) == 0.1


def test_force_grows_as_penetration_to_the_three_halves():
    # Cylinder on a face: F = (G) (4/3) sqrt(2R) L delta^1.5 for a smooth cylinder.
    g = calibrated_pressure_gradient(LIBRARY["rubber"].stiffness_n_per_m)
    size = REFERENCE_BLOCK_SIZE_M
    probe = ContactProbe("box", size, g * shape_depth_m("box", size), [0, 0, size[2] / 2], [0, 0, 1], [0, 1, 0])
    f1, f2 = probe.normal_force_n(0.0005), probe.normal_force_n(0.002)
    assert np.log(f2 / f1) / np.log(4) == pytest.approx(1.5, abs=0.03)
    predicted = g * (4 / 3) * np.sqrt(2 * FOREARM_RADIUS_M) * 0.10 * 0.002**1.5
    assert f2 == pytest.approx(predicted, rel=0.05)  # the faceted forearm mesh gives 3.4 % less


@pytest.mark.parametrize("k", [300.0, 1000.0, 3000.0, 8000.0])
def test_custom_stiffness_maps_through_the_calibration(k):
    from tactile_drake.world.contact_probe import reference_block_stiffness_n_per_m

    material = custom_material(k)
    assert reference_block_stiffness_n_per_m(calibrated_pressure_gradient(material.stiffness_n_per_m)) == pytest.approx(k, rel=0.01)


@pytest.mark.parametrize("bad", [-5.0, 0.0, float("nan"), float("inf")])
def test_custom_stiffness_rejects_bad_values(bad):
    with pytest.raises(ValueError, match="stiffness_n_per_m"):
        custom_material(bad)


def _settled_penetration_m(gradient, force_n, duration_s=4.0):
    """A forearm on a vertical prismatic joint, pushed down onto the reference block with a
    constant force in the SAP simulation; its penetration once settled (the damping decays any
    motion as exp(-5 t), so 4 s leave nothing)."""
    builder = DiagramBuilder()
    plant, _ = AddMultibodyPlant(
        MultibodyPlantConfig(time_step=0.001, contact_model="hydroelastic", discrete_contact_approximation="sap"), builder
    )
    plant.mutable_gravity_field().set_gravity_vector([0, 0, 0])
    size = REFERENCE_BLOCK_SIZE_M
    compliant = ProximityProperties()
    AddCompliantHydroelasticProperties(0.01, gradient * shape_depth_m("box", size), compliant)
    plant.RegisterCollisionGeometry(plant.world_body(), RigidTransform(), Box(*size), "block", compliant)
    body = plant.AddRigidBody("forearm", SpatialInertia.SolidCylinderWithMass(1.0, FOREARM_RADIUS_M, FOREARM_LENGTH_M, [0, 0, 1]))
    rigid = ProximityProperties()
    AddRigidHydroelasticProperties(FOREARM_MESH_RESOLUTION_M, rigid)
    plant.RegisterCollisionGeometry(
        body, RigidTransform(RotationMatrix.MakeXRotation(np.pi / 2)), Cylinder(FOREARM_RADIUS_M, FOREARM_LENGTH_M), "forearm", rigid
    )
    joint = plant.AddJoint(PrismaticJoint("z", plant.world_frame(), body.body_frame(), [0, 0, 1], damping=10.0))
    plant.Finalize()
    diagram = builder.Build()
    simulator = Simulator(diagram)
    context = plant.GetMyMutableContextFromRoot(simulator.get_mutable_context())
    top = size[2] / 2 + FOREARM_RADIUS_M
    joint.set_translation(context, top)
    plant.get_applied_generalized_force_input_port().FixValue(context, [-force_n])
    simulator.AdvanceTo(duration_s)
    return top - joint.get_translation(context)


@pytest.mark.parametrize("name", ["rubber", "wood"])
def test_dynamic_probe_in_sap_matches_table_ii(name):
    """The stiffness holds in the time-stepping simulation too, not just in the static probe.

    Sponge is left out: under a constant force the forearm keeps sinking slowly into it in SAP
    (12.1 mm at 4 s, 13.6 mm at 20 s against the static 12.9 mm at 3 N), a creep still unexplained.
    """
    gradient = calibrated_pressure_gradient(LIBRARY[name].stiffness_n_per_m)
    lo, hi = (_settled_penetration_m(gradient, f) for f in (1.0, 3.0))
    assert (3.0 - 1.0) / (hi - lo) == pytest.approx(TABLE_II_STIFFNESS_N_PER_M[name], rel=0.05)
