"""The controllers and their plain math: joint impedance (`joint_impedance.py`,
`joint_impedance_controller.py`), the contour tracker and its stages (`contour_following.py`;
`contour_params.py` its parameters, `contour_state.py` its stages and state, `contour_motion.py`
each stage's motion, `contour_stages.py` the stage machine, `contour_tracker.py` the system),
the press and probe controllers and the motor loops they share (`motor_loops.py`, and
`motor_loop_controller.py` their systems' common base), seed 001's minimum impedance (`minimum_impedance_law.py`,
`minimum_impedance_controller.py`, the WAM's model `wam_dynamics.py`), seed 002's redundancy and
extended impedance (`redundancy.py`, `extended_impedance_law.py`, `rigid_arm_model.py`,
`extended_impedance_controller.py`),
and the tip trajectories they follow.

It may import `base`, `world`, `arms`, `hardware` and `perception`; not `core`, which stands
beside it.
"""
