"""Rigid-body suspension model, OSEM geometry, noise models and the plant simulator.

Middle package of the suite: it may import ``quad_msgs_tools``; only ``quad_damping``
imports it. Everything but ``sim_node`` is pure Python with no rclpy import.
"""
