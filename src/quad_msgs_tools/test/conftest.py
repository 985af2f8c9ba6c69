"""Fixtures of the quad_msgs_tools tests: a private ROS domain and context per test."""

import os

import pytest


def _domain_id():
    # 1..100, from the pid, so concurrent test runs of other engineers do not cross-talk
    return 1 + (os.getpid() * 7 + 13) % 100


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
