"""What a real arm has between its motors and its controller: the torque sensors (`sensor_model.py`
their reading as plain math, `torque_sensor.py` their Diagram of Drake's C++ systems), the
encoders of each kind of arm, the wrist force/torque sensor, the motor drive (`motor_drive.py`,
Drake's C++ systems too; `hardware_diagram.py` the class of such a Diagram), the joints' friction
and stiction, and the sensor faults a scenario injects (`sensor_faults.py` what a fault does to a
reading, `sensor_fault_injector.py` the system that applies them).

It may import `base`, `world` and `arms`.
"""
