"""Fixtures of the quad_msgs_tools tests: a private ROS domain and context per test."""

import pytest

from quad_msgs_tools.ros_testing import unique_domain_id


@pytest.fixture(scope="session")
def ros_domain():
    """The ROS domain id of this test process: one that no other process on this machine
    holds (concurrent runs do not cross-talk), the same for every test of the session."""
    return unique_domain_id()


@pytest.fixture
def ros_ctx(ros_domain):
    """A fresh, initialised rclpy context in this process's domain; shut down afterwards."""
    from rclpy.context import Context
    from quad_msgs_tools.node_runtime import init_context, shutdown_context
    ctx = Context()
    init_context(args=[], domain_id=ros_domain, context=ctx)
    yield ctx
    shutdown_context(None, (), ctx)
