"""mission: run a mission's node graph, each node in its own OS process.

At this stage the graph is the terrain server: it is started on a fresh ROS domain with
discovery on loopback, waited for by its service, asked for its layers, and stopped."""
import argparse
import os
import sys
import time

from .processes import NodeProcess, isolated_ros_env


def parse_args(argv):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--terrain-config", default="config/terrain.yaml",
                        help="ROS 2 parameter file of the terrain server")
    parser.add_argument("--terrain", default="", help="override terrain_source: a DEM path or 'synthetic'")
    parser.add_argument("--log-dir", default="log/mission", help="where each node's log is written")
    parser.add_argument("--timeout", type=float, default=300.0, help="seconds to wait for the terrain server")
    return parser.parse_args(argv)


def main(argv=None):
    args = parse_args(argv)
    if not os.path.isfile(args.terrain_config):
        print(f"mission: error: terrain config {args.terrain_config} not found", file=sys.stderr)
        return 2
    env = isolated_ros_env()
    os.environ.update({k: env[k] for k in ("ROS_DOMAIN_ID", "ROS_AUTOMATIC_DISCOVERY_RANGE")})
    ros_args = ["--ros-args", "--params-file", args.terrain_config]
    if args.terrain:
        ros_args += ["-p", f"terrain_source:={os.path.abspath(args.terrain)}"]
    print(f"mission: ROS_DOMAIN_ID={env['ROS_DOMAIN_ID']}, discovery on loopback")
    t0 = time.monotonic()
    server = NodeProcess("terrain_server", "terrain_server", ros_args, env=env,
                         log_path=os.path.join(args.log_dir, "terrain_server.log"))
    print(f"mission: started terrain_server (pid {server.pid})")
    try:
        return _query_terrain(server, args.timeout, t0)
    finally:
        code = server.stop()
        print(f"mission: stopped terrain_server (pid {server.pid}, exit {code})")


def _query_terrain(server, timeout, t0):
    import rclpy
    from swarm_msgs.srv import GetTerrain

    rclpy.init()
    node = rclpy.create_node("mission_launcher")
    try:
        client = node.create_client(GetTerrain, "/terrain_server/get_terrain")
        deadline = time.monotonic() + timeout
        while not client.wait_for_service(timeout_sec=0.5):
            if not server.alive() or time.monotonic() > deadline:
                why = "exited" if not server.alive() else f"not ready after {timeout:.0f} s"
                print(f"mission: error: terrain_server {why}; its log:\n{server.log_text()}", file=sys.stderr)
                return 1
        future = client.call_async(GetTerrain.Request(include_layers=True))
        rclpy.spin_until_future_complete(node, future, timeout_sec=60.0)
        response = future.result()
        if response is None or not response.success:
            print(f"mission: error: GetTerrain failed: {getattr(response, 'message', 'no answer')}", file=sys.stderr)
            return 1
        g = response.grid
        print(f"mission: terrain ready after {time.monotonic() - t0:.1f} s")
        print(f"  grid        {g.rows} x {g.cols} cells of {g.cell_size:g} m ({g.crs})")
        print(f"  layers      {response.message}")
        print(f"  threats     {', '.join(t.name for t in response.threats) or 'none'}")
        print(f"  hash        {response.content_hash}")
        return 0
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


if __name__ == "__main__":
    sys.exit(main())
