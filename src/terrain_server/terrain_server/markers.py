"""Foxglove/RViz visualisation of the terrain and threats (visualization_msgs, no rclpy)."""
import numpy as np
from geometry_msgs.msg import Point, TransformStamped
from std_msgs.msg import ColorRGBA
from visualization_msgs.msg import Marker, MarkerArray

MAX_MESH_SIDE = 160   # vertices per side of the terrain mesh; larger grids are subsampled
RING_POINTS = 72


def _color(r, g, b, a=1.0):
    return ColorRGBA(r=float(r), g=float(g), b=float(b), a=float(a))


def _elevation_colour(t):
    # green lowlands -> brown -> white peaks
    t = float(np.clip(t, 0.0, 1.0))
    if t < 0.5:
        return _color(0.20 + 0.6 * t, 0.55 - 0.2 * t, 0.20, 1.0)
    return _color(0.5 + 0.5 * (t - 0.5) * 2, 0.45 + 0.55 * (t - 0.5) * 2, 0.2 + 0.8 * (t - 0.5) * 2, 1.0)


def terrain_mesh(layers, frame_id, stamp):
    grid, elev = layers.grid, layers.elevation
    step = max(1, int(np.ceil(max(grid.rows, grid.cols) / MAX_MESH_SIDE)))
    rows = np.arange(0, grid.rows, step)
    cols = np.arange(0, grid.cols, step)
    xs, _ = grid.centre_of(0, cols)
    _, ys = grid.centre_of(rows, 0)
    z = elev[np.ix_(rows, cols)].astype(float)
    lo, hi = float(z.min()), float(z.max())
    span = max(hi - lo, 1.0)
    marker = Marker(type=Marker.TRIANGLE_LIST, action=Marker.ADD, ns="terrain", id=0)
    marker.header.frame_id = frame_id
    marker.header.stamp = stamp
    marker.pose.orientation.w = 1.0
    marker.scale.x = marker.scale.y = marker.scale.z = 1.0
    marker.color = _color(1, 1, 1, 1)
    for i in range(len(rows) - 1):
        for j in range(len(cols) - 1):
            quad = [(i, j), (i + 1, j), (i + 1, j + 1), (i, j), (i + 1, j + 1), (i, j + 1)]
            for a, b in quad:
                marker.points.append(Point(x=float(xs[b]), y=float(ys[a]), z=float(z[a, b])))
                marker.colors.append(_elevation_colour((z[a, b] - lo) / span))
    return marker


def threat_markers(layers, frame_id, stamp):
    out = []
    grid = layers.grid
    for i, threat in enumerate(layers.threats):
        r, c = (int(v) for v in grid.cell_of(threat.x, threat.y))
        ground = float(layers.elevation[r, c])
        for ns, radius, colour in (("detect_ring", threat.detect_radius, _color(1.0, 0.6, 0.0)),
                                   ("kill_ring", threat.kill_radius, _color(0.9, 0.0, 0.0))):
            ring = Marker(type=Marker.LINE_STRIP, action=Marker.ADD, ns=ns, id=i)
            ring.header.frame_id = frame_id
            ring.header.stamp = stamp
            ring.pose.orientation.w = 1.0
            ring.scale.x = max(grid.cell_size * 0.15, 20.0)
            ring.color = colour
            for a in np.linspace(0, 2 * np.pi, RING_POINTS + 1):
                ring.points.append(Point(x=threat.x + radius * np.cos(a), y=threat.y + radius * np.sin(a),
                                         z=ground + threat.antenna_height))
            out.append(ring)
        site = Marker(type=Marker.CYLINDER, action=Marker.ADD, ns="threat_site", id=i)
        site.header.frame_id = frame_id
        site.header.stamp = stamp
        site.pose.position = Point(x=threat.x, y=threat.y, z=ground + threat.antenna_height / 2)
        site.pose.orientation.w = 1.0
        site.scale.x = site.scale.y = max(grid.cell_size, 200.0)
        site.scale.z = max(threat.antenna_height, 50.0)
        site.color = _color(0.9, 0.0, 0.0)
        label = Marker(type=Marker.TEXT_VIEW_FACING, action=Marker.ADD, ns="threat_label", id=i, text=threat.name)
        label.header = site.header
        label.pose.position = Point(x=threat.x, y=threat.y, z=ground + threat.antenna_height + 600.0)
        label.pose.orientation.w = 1.0
        label.scale.z = 500.0
        label.color = _color(1, 1, 1)
        out += [site, label]
    return out


def terrain_marker_array(layers, frame_id, stamp):
    return MarkerArray(markers=[terrain_mesh(layers, frame_id, stamp)] + threat_markers(layers, frame_id, stamp))


def static_transform(parent, child, stamp):
    tf = TransformStamped()
    tf.header.frame_id = parent
    tf.header.stamp = stamp
    tf.child_frame_id = child
    tf.transform.rotation.w = 1.0
    return tf
