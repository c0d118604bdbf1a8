"""Clients' side of the terrain server: fetch the layers once at start-up (the planners and
the agent hosts do)."""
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
        future = client.call_async(GetTerrain.Request(include_layers=include_layers))
        rclpy.spin_until_future_complete(node, future, timeout_sec=timeout)
        response = future.result()
        if response is None or not response.success:
            raise TerrainInputError(f"terrain_service: {service} gave no terrain "
                                    f"({getattr(response, 'message', 'no answer')})")
        return response
    finally:
        node.destroy_client(client)
