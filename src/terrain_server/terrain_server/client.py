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


def grid_of(g):
    """The Grid of a GridInfo message."""
    from .grid import Grid
    return Grid(int(g.rows), int(g.cols), float(g.cell_size), float(g.origin_x), float(g.origin_y),
                str(g.crs) or "local", float(g.crs_origin_x), float(g.crs_origin_y))


def threats_of(msgs) -> list:
    """terrain_server Threats of a GetTerrain response's (or a plan's) Threat messages."""
    from .threats import Threat
    return [Threat(name=t.name, x=float(t.position.x), y=float(t.position.y), antenna_height=float(t.antenna_height),
                   detect_radius=float(t.detect_radius), kill_radius=float(t.kill_radius),
                   lethality=float(t.lethality), hidden=bool(t.hidden)) for t in msgs]


def layers_of(response):
    """The Layers of a GetTerrain response (include_layers=True) with every threat, hidden
    ones too: the per-threat masks, from which Layers.planned derives what a plan knows
    (detect, kill and masked_agl are the served ones, of the threats known at take-off).
    TerrainInputError when a layer has the wrong size."""
    import numpy as np

    from .layers import LayerParams, Layers
    grid = grid_of(response.grid)
    shape = (grid.rows, grid.cols)
    threats = threats_of(response.threats)
    arrays = {}
    for name, count in (("elevation", 1), ("detect", 1), ("kill", 1), ("terrain", 1), ("masked_agl", 1),
                        ("threat_masked_agl", len(threats))):
        data = np.asarray(getattr(response, name), dtype=np.float32)
        if data.size != count * shape[0] * shape[1]:
            raise TerrainInputError(f"GetTerrain: '{name}' has {data.size} values, expected {count} x "
                                    f"{shape[0]} x {shape[1]}")
        arrays[name] = data.reshape((count, *shape) if name == "threat_masked_agl" else shape)
    params = LayerParams(float(response.clearance), float(response.hideability_radius), float(response.observer_height))
    return Layers(grid, threats, params, response.content_hash, **arrays)
