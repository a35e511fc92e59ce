"""Teleoperation wing (above the backends): glove to hand, live (``loop``), the glove's
calibration session (``calibrate``) and the live view (``view``).
"""
