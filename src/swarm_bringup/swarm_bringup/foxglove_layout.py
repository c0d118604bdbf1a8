"""The Foxglove layout of one mission: config/foxglove/mission_layout.json with the 3-D
panel's camera on the mission's depot, far enough back to see its whole terrain, written
beside the bag (foxglove_layout.json): a mission anywhere opens on its own swarm, not on the
default mission's depot."""
import copy
import json
import os

TEMPLATE = os.path.join(os.path.dirname(os.path.realpath(__file__)), "..", "..", "..", "config", "foxglove",
                        "mission_layout.json")
LAYOUT_FILE = "foxglove_layout.json"
VIEW_OF_EXTENT = 0.5        # the camera's distance, as a fraction of the terrain's longer side


def template_path() -> str:
    """The shipped layout: the project's config/foxglove (from the source tree or SWARM_ROOT)."""
    root = os.environ.get("SWARM_ROOT")
    path = os.path.join(root, "config", "foxglove", "mission_layout.json") if root else TEMPLATE
    return os.path.normpath(path)


def mission_layout(template: dict, depot, width_m: float, height_m: float) -> dict:
    """The layout with every 3-D panel looking at `depot` (map x, y metres) from
    VIEW_OF_EXTENT of the terrain's longer side."""
    out = copy.deepcopy(template)
    for key, panel in out["configById"].items():
        if key.startswith("3D!"):
            # the app puts the camera at the followed frame's origin (here the map's, "target")
            # plus the view's offset: the depot goes in the offset (Foxglove Studio 1.48 shows
            # it as the 3-D settings' View target)
            camera = panel["cameraState"]
            height = camera["targetOffset"][2] or camera["target"][2]
            camera["target"] = [0, 0, 0]
            camera["targetOffset"] = [round(float(depot[0]), 1), round(float(depot[1]), 1), height]
            camera["distance"] = round(VIEW_OF_EXTENT * max(width_m, height_m))
    return out


def write_mission_layout(bag_path, depot, width_m, height_m) -> str:
    with open(template_path()) as handle:
        layout = mission_layout(json.load(handle), depot, width_m, height_m)
    path = os.path.join(bag_path, LAYOUT_FILE)
    with open(path, "w") as handle:
        json.dump(layout, handle, indent=2)
    return path
