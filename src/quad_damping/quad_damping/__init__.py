"""Damping control laws, design studies, damping node, supervisor and bring-up.

Top package of the suite: it may import ``quad_plant_sim`` and ``quad_msgs_tools``;
nothing imports it. Pure cores (filters, bank, laws, analysis, ...) import no rclpy.
"""
