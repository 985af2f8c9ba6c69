"""Fixtures of the quad_msgs_tools tests: a private ROS domain and context per test."""


import pytest

from quad_msgs_tools.ros_testing import unique_domain_id


def _domain_id():
    # a domain no other process on this machine holds: concurrent runs do not cross-talk
    return unique_domain_id()


@pytest.fixture
def ros_domain():
    """The ROS domain id of this test process."""
    return _domain_id()


@pytest.fixture
def ros_ctx():
    """A fresh, initialised rclpy context in this process's domain; shut down afterwards."""
    from rclpy.context import Context
    from quad_msgs_tools.node_runtime import init_context, shutdown_context
    ctx = Context()
    init_context(args=[], domain_id=_domain_id(), context=ctx)
    yield ctx
    shutdown_context(None, (), ctx)
