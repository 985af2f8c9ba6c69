"""Conventions, message helpers, rosbag2 I/O and offline review for the quad damping suite.

This is the bottom package of the suite: it imports nothing from ``quad_plant_sim`` or
``quad_damping``.
"""
