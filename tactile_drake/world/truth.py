"""Ground truth from the plant's contact results: for logs and scores only.

Nothing in perception or control may read these ports; they feed loggers and `summary.json`.
"""

import math

import numpy as np
from pydrake.multibody.plant import ContactResults, MultibodyPlant
from pydrake.systems.framework import LeafSystem

from tactile_drake.base.signal_layout import SignalLayout
from tactile_drake.world.contact_probe import ContactProbe
from tactile_drake.world.objects import PlacedObject, outward_normal_O

# Layout of the truth vector, by name: the total force the world exerts on the arm, its magnitude,
# the contact's centre of pressure (see centre_of_pressure), the mean contact normal pointing into
# the arm, the number of contacts, and the index of the arm body that carries the largest force
# (-1 without contact). World frame, newtons and metres.
TRUTH = SignalLayout(("force_W", 3), "force_n", ("centre_of_pressure_W", 3), ("normal_W", 3), "contact_count", "body_index")


class ContactTruth(LeafSystem):
    """The total contact force the world exerts on the arm, where, and along which normal.

    Python: it reads the plant's ContactResults (an abstract value) contact by contact.

    Input ports:
        contact_results: the plant's ContactResults.
    Output ports:
        truth: [force_W (N, 3), |force| (N), centre of pressure_W (m, 3), normal_W (3), contact count,
            body index of the most loaded arm link].
    """

    def __init__(self, plant: MultibodyPlant, arm_instance):
        super().__init__()
        self._arm_bodies = set(plant.GetBodyIndices(arm_instance))
        self._geometry_body = {
            g: int(b)
            for b in self._arm_bodies
            for g in plant.GetCollisionGeometriesForBody(plant.get_body(b))
        }
        self._arm_geometries = set(self._geometry_body)
        self._results_port = self.DeclareAbstractInputPort(
            "contact_results", plant.get_contact_results_output_port().Allocate()
        )
        self.DeclareVectorOutputPort("truth", TRUTH.size, self._calc, {self._results_port.ticket()})

    def _calc(self, context, output):
        results: ContactResults = self._results_port.Eval(context)
        forces, points, bodies, moments = [], [], [], []
        for i in range(results.num_hydroelastic_contacts()):
            info = results.hydroelastic_contact_info(i)
            surface = info.contact_surface()
            spatial = info.F_Ac_W()  # on the body of geometry M, at the surface's centroid
            if surface.id_M() in self._arm_geometries:
                sign = 1.0
                bodies.append(self._geometry_body[surface.id_M()])
            elif surface.id_N() in self._arm_geometries:
                sign = -1.0
                bodies.append(self._geometry_body[surface.id_N()])
            else:
                continue
            forces.append([sign * f for f in spatial.translational().tolist()])
            moments.append([sign * m for m in spatial.rotational().tolist()])
            points.append(surface.centroid().tolist())
        for i in range(results.num_point_pair_contacts()):
            info = results.point_pair_contact_info(i)
            a, b = info.bodyA_index() in self._arm_bodies, info.bodyB_index() in self._arm_bodies
            if a == b:
                continue  # the arm touching itself, or nothing of the arm
            f = info.contact_force().tolist()  # on body B
            forces.append(f if b else [-x for x in f])
            moments.append([0.0, 0.0, 0.0])
            bodies.append(int(info.bodyB_index() if b else info.bodyA_index()))
            points.append(info.contact_point().tolist())
        output.SetFromVector(truth_vector(forces, moments, points, bodies))


def truth_vector(forces, moments, points, bodies) -> np.ndarray:
    """The TRUTH vector of the contacts on the arm, each a force (N, 3, world frame) and a moment
    (N m) at its point (m), on an arm body (its index): the total force, its magnitude, the
    `centre_of_pressure`, the mean normal (the total's direction), the count and the body that
    carries the largest force (-1 and zeros without contact). Plain floats: one or two contacts
    a tick, where numpy's per-call cost would be most of the work."""
    out = np.zeros(TRUTH.size)
    out[TRUTH["body_index"]] = -1
    if not forces:
        return out
    total = [sum(f[k] for f in forces) for k in range(3)]
    magnitude = math.sqrt(total[0] ** 2 + total[1] ** 2 + total[2] ** 2)
    norms = [math.sqrt(f[0] ** 2 + f[1] ** 2 + f[2] ** 2) for f in forces]
    weights = [w / sum(norms) for w in norms] if sum(norms) > 0 else [1.0 / len(forces)] * len(forces)
    out[TRUTH["force_W"]] = total
    out[TRUTH["force_n"]] = magnitude
    out[TRUTH["centre_of_pressure_W"]] = centre_of_pressure(forces, moments, points, weights)
    out[TRUTH["normal_W"]] = [x / magnitude for x in total] if magnitude > 0 else 0.0
    out[TRUTH["contact_count"]] = len(forces)
    out[TRUTH["body_index"]] = bodies[max(range(len(weights)), key=weights.__getitem__)]
    return out


def centre_of_pressure(forces, moments, points, weights) -> list:
    """The point of the total force's line of action nearest to the force-weighted centroid of
    the contact surfaces: where a single force would act to give the same force and moment.
    For a large, curved (soft) contact the area centroid of the surface lies off that line.
    (Sequences of 3-vectors, plain floats.)"""
    centroid = [sum(w * p[k] for w, p in zip(weights, points)) for k in range(3)]
    total = [sum(f[k] for f in forces) for k in range(3)]
    moment = [sum(m[k] for m in moments) for k in range(3)]
    for f, p in zip(forces, points):
        r = [p[k] - centroid[k] for k in range(3)]
        moment = [moment[0] + r[1] * f[2] - r[2] * f[1], moment[1] + r[2] * f[0] - r[0] * f[2], moment[2] + r[0] * f[1] - r[1] * f[0]]
    norm2 = total[0] ** 2 + total[1] ** 2 + total[2] ** 2
    if norm2 <= 0:
        return centroid
    along = [total[1] * moment[2] - total[2] * moment[1], total[2] * moment[0] - total[0] * moment[2], total[0] * moment[1] - total[1] * moment[0]]
    return [centroid[k] + along[k] / norm2 for k in range(3)]


def probe_true_stiffness_n_per_m(obj: PlacedObject, centroid_W, forearm_axis_W, push_W=None, tip: bool = False):
    """The object's own stiffness where the arm touched it: the forearm probe at the contact
    centroid, along the undeformed surface's normal there (or, where given, along the true
    contact force on the arm `push_W`: at a box's vertex the face normals do not say which way
    the arm pushed), with the forearm's axis (world frame); with `tip`, the probe is the
    forearm's end as it stands, its rounded tip and the side behind it, for a contact there.
    """
    R_OW = obj.X_WO.rotation().inverse()
    centroid_O = obj.X_WO.inverse() @ np.asarray(centroid_W)
    if push_W is None:
        normal_O = outward_normal_O(obj.shape, obj.spec.size_m, centroid_O)
    else:
        normal_O = R_OW @ (np.asarray(push_W, dtype=float) / np.linalg.norm(push_W))
    # Start the probe 5 cm outside the (deformed) contact so the search brackets the first touch
    # (a soft object's contact lies centimetres inside its undeformed surface).
    start_O = centroid_O + 0.05 * normal_O
    probe = ContactProbe(
        obj.shape,
        obj.spec.size_m,
        obj.hydroelastic_modulus_pa,
        surface_point_m=start_O,
        normal=normal_O,
        probe_axis=R_OW @ np.asarray(forearm_axis_W),
        max_depth_m=0.095,
        tip=tip,
        resolution_hint_m=obj.resolution_hint_m,
    )
    return probe.secant_stiffness().stiffness_n_per_m
