"""terrain_server node: loads or computes the layers, serves GetTerrain and QueryVisibility,
and latches a MarkerArray of the terrain and threats with /tf_static for Foxglove."""
import math

import numpy as np
import rclpy
from builtin_interfaces.msg import Time
from geometry_msgs.msg import Point
from rcl_interfaces.msg import ParameterDescriptor
from rclpy.node import Node
from tf2_msgs.msg import TFMessage
from visualization_msgs.msg import MarkerArray

from swarm_contracts import names
from swarm_contracts.qos import LATCHED_QOS
from swarm_contracts.status import READY, StatusWriter, node_or_exit, spin_until_shutdown
from swarm_msgs.msg import GridInfo
from swarm_msgs.msg import Threat as ThreatMsg
from swarm_msgs.srv import GetTerrain, QueryVisibility

from .errors import TerrainInputError
from .layers import load_or_compute
from .markers import static_transform, terrain_marker_array
from .scenario import TerrainSettings, build_terrain, load_threats

PARAMETERS = {       # name: (default, description); the terrain's own from TerrainSettings
    **TerrainSettings.parameters(),
    "frame_id": (names.MAP_FRAME, "frame of every published position"),
}


def grid_info(grid):
    return GridInfo(origin_x=grid.origin_x, origin_y=grid.origin_y, cell_size=grid.cell_size,
                    rows=grid.rows, cols=grid.cols, crs=grid.crs,
                    crs_origin_x=grid.crs_origin_x, crs_origin_y=grid.crs_origin_y)


def threat_msgs(threats):
    return [ThreatMsg(name=t.name, position=Point(x=t.x, y=t.y), antenna_height=t.antenna_height,
                      detect_radius=t.detect_radius, kill_radius=t.kill_radius, lethality=t.lethality,
                      hidden=t.hidden)
            for t in threats]


class TerrainServer(Node):
    def __init__(self):
        super().__init__(names.TERRAIN_SERVER)
        for name, (default, text) in PARAMETERS.items():
            self.declare_parameter(name, default, ParameterDescriptor(description=text))
        p = {name: self.get_parameter(name).value for name in PARAMETERS}
        settings = TerrainSettings.from_parameters(p)
        self.frame_id = p["frame_id"]
        log = self.get_logger()
        terrain = build_terrain(settings)
        for note in terrain.notes:
            log.info(note)
        threats = load_threats(settings.threats_file, terrain)
        self.layers = load_or_compute(terrain, threats, settings.layer_params(), settings.layer_cache_dir, log.info)
        log.info(self.layers.summary())
        # what planners plan on at take-off: the layers of the threats known then (a pop-up
        # threat's are derived from its mask, sent too, once it reveals itself)
        self.served = self.layers
        if any(t.hidden for t in threats):
            self.served = self.layers.planned(self.layers.visible_threats())
            log.info(f"{len(threats) - len(self.served.threats)} hidden (pop-up) threats: served layers of "
                     f"the other {len(self.served.threats)}, hash {self.served.content_hash[:12]}")

        self.create_service(GetTerrain, names.GET_TERRAIN_SERVICE, self.on_get_terrain)
        self.create_service(QueryVisibility, names.QUERY_VISIBILITY_SERVICE, self.on_query_visibility)
        # latched map data, valid from the mission's start: sim time 0, the one time base of
        # a mission's bag (the sim clock's /clock), not this host's wall clock
        stamp = Time()
        self.markers_pub = self.create_publisher(MarkerArray, names.TERRAIN_MARKERS, LATCHED_QOS)
        self.tf_pub = self.create_publisher(TFMessage, names.TF_STATIC, LATCHED_QOS)
        self.tf_pub.publish(TFMessage(transforms=[static_transform(names.WORLD_FRAME, self.frame_id, stamp)]))
        self.markers_pub.publish(terrain_marker_array(self.layers, self.frame_id, stamp))
        log.info(f"ready: serving {names.GET_TERRAIN_SERVICE} and {names.QUERY_VISIBILITY_SERVICE}")
        StatusWriter(self).send(READY, content_hash=self.served.content_hash, threats=len(threats),
                                layers_from_cache=self.layers.from_cache)

    def on_get_terrain(self, request, response):
        L = self.served
        response.success = True
        response.message = L.summary()
        response.grid = grid_info(L.grid)
        response.content_hash = L.content_hash
        response.clearance = L.params.clearance
        response.hideability_radius = L.params.hideability_radius
        response.observer_height = L.params.observer_height
        response.threats = threat_msgs(self.layers.threats)
        if request.include_layers:
            for name in ("elevation", "detect", "kill", "terrain", "masked_agl"):
                setattr(response, name, np.ascontiguousarray(getattr(L, name), np.float32).ravel())
            response.threat_masked_agl = np.ascontiguousarray(self.layers.threat_masked_agl, np.float32).ravel()
        return response

    def on_query_visibility(self, request, response):
        try:
            clearance = request.clearance if request.clearance >= 0 else self.layers.params.clearance
            if not math.isfinite(clearance):
                raise TerrainInputError(f"clearance: must be finite, got {request.clearance}")
            if not request.points:
                raise TerrainInputError("points: empty request")
            points = [(p.x, p.y) for p in request.points]
            if request.mode == QueryVisibility.Request.MODE_POINTS:
                result = self.layers.query_points(points, clearance)
            elif request.mode == QueryVisibility.Request.MODE_SEGMENTS:
                result = self.layers.query_segments(points, clearance)
            else:
                raise TerrainInputError(f"mode: {request.mode} is neither MODE_POINTS (0) nor MODE_SEGMENTS (1)")
        except TerrainInputError as exc:
            response.success = False
            response.message = str(exc)
            return response
        response.success = True
        response.visible_threat_count = [len(v) for v in result["visible"]]
        response.visible_threats = [",".join(v) for v in result["visible"]]
        response.max_masked_agl = [float(v) for v in result["max_masked_agl"]]
        response.hideability = [float(v) for v in result["hideability"]]
        response.exposure_length = [float(v) for v in result["exposure_length"]]
        return response


def main(args=None):
    node = node_or_exit(names.TERRAIN_SERVER, TerrainServer, (TerrainInputError,), args)
    spin_until_shutdown(node, lambda: rclpy.spin(node))


if __name__ == "__main__":
    main()
