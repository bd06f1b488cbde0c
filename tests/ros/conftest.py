from __future__ import annotations

import threading

import pytest


@pytest.fixture
def ros_node():
    """A node on its own rclpy context, spun in a background thread; torn down in order."""
    import rclpy
    from rclpy.context import Context
    from rclpy.executors import SingleThreadedExecutor

    context = Context()
    rclpy.init(context=context)
    node = rclpy.create_node("test_observer", context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    thread = threading.Thread(target=executor.spin, daemon=True)
    thread.start()
    try:
        yield node
    finally:
        executor.shutdown()          # stop spinning before the node goes away
        thread.join(timeout=5.0)
        node.destroy_node()
        rclpy.shutdown(context=context)
