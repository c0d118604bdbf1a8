"""Clients' side of the terrain server: fetch the layers once at start-up (the planners and
the agent hosts do)."""
import time

import rclpy

from swarm_msgs.srv import GetTerrain

from .errors import TerrainInputError


def fetch_terrain(node, service: str, timeout: float, include_layers=True):
    """The GetTerrain response (with layers unless include_layers is False) of `service`;
    TerrainInputError naming the parameter and saying why when the server is not there
    within `timeout` s or refuses."""
    client = node.create_client(GetTerrain, service)
    try:
        if not client.wait_for_service(timeout_sec=timeout):
            raise TerrainInputError(f"terrain_service: {service} not available after {timeout:.0f} s; "
                                    "is the terrain server running on this ROS domain?")
        response = _call_with_retries(node, client, GetTerrain.Request(include_layers=include_layers), timeout)
        if response is None or not response.success:
            raise TerrainInputError(f"terrain_service: {service} gave no terrain "
                                    f"({getattr(response, 'message', 'no answer')})")
        return response
    finally:
        node.destroy_client(client)


RETRY_S = 15.0     # a request not answered in this long is sent again


def _call_with_retries(node, client, request, timeout):
    """The response, or None after `timeout` s. The request is sent again every RETRY_S: a
    server whose reply writer had not yet matched this client's reader (discovery over a
    slow, lossy link) sends its one reply to nobody; the request is idempotent."""
    deadline = time.monotonic() + timeout
    while True:
        future = client.call_async(request)
        rclpy.spin_until_future_complete(node, future, timeout_sec=max(0.0, min(RETRY_S, deadline - time.monotonic())))
        if future.done() or time.monotonic() >= deadline:
            return future.result() if future.done() else None
        client.remove_pending_request(future)
        node.get_logger().warn(f"{client.srv_name}: no answer after {RETRY_S:.0f} s; asking again")
