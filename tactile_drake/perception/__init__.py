"""What the controller makes of its sensors: the arm's model, the contact observers (gravity and
momentum), contact detection and localisation, the contact estimator and object stiffness, the
line contact locator and the shape and contour of what it touched, the torque calibration, and
fault detection. Each system sits beside its plain math: `contact_estimation.py` and
`contact_estimator.py`, `line_contact_location.py` and `line_contact_locator.py`,
`fault_detection.py` and `fault_monitor.py`, `contact_detection.py` and the observers.

It may import `base`, `world`, `arms` and `hardware`; nothing here reads the plant's contacts.
"""
