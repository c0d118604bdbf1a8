"""One colour per sub-swarm wherever it is drawn: the recorder's markers, the report's plots
and the Foxglove layout's Map panel take it from colours.py."""
import json
import os

from swarm_bringup.colours import TAB10, subswarm_hex, subswarm_rgb
from swarm_bringup.recorder import colour
from swarm_contracts import names

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..", ".."))


def test_the_palette_is_matplotlibs_tab10_repeated():
    import matplotlib
    from matplotlib import colors
    tab10 = [colors.to_hex(c) for c in matplotlib.colormaps["tab10"].colors]
    assert list(TAB10) == tab10
    assert subswarm_hex(12) == subswarm_hex(2)
    assert subswarm_rgb(1) == colors.to_rgb(TAB10[1])


def test_the_recorders_markers_and_the_layouts_map_use_it():
    c = colour(3)
    assert (c.r, c.g, c.b) == subswarm_rgb(3) and c.a == 1.0
    with open(os.path.join(ROOT, "config", "foxglove", "mission_layout.json")) as handle:
        layout = json.load(handle)
    panel = next(v for k, v in layout["configById"].items() if "topicColors" in v)
    fixes = {t: c for t, c in panel["topicColors"].items() if t.startswith(names.subswarm_fix_topic(0)[:-len("0/fix")])}
    assert fixes and all(c == subswarm_hex(int(t.split("_")[-1].split("/")[0])) for t, c in fixes.items()), fixes


def test_a_missions_layout_looks_at_its_depot_and_loads_the_map_panel_by_its_id(tmp_path):
    from swarm_bringup.foxglove_layout import LAYOUT_FILE, write_mission_layout
    path = write_mission_layout(str(tmp_path), (412000.0, 118000.0), 60000.0, 30000.0)
    assert os.path.basename(path) == LAYOUT_FILE
    with open(path) as handle:
        layout = json.load(handle)
    camera = layout["configById"]["3D!mission"]["cameraState"]
    assert camera["targetOffset"][:2] == [412000.0, 118000.0] and camera["distance"] == 30000
    # Foxglove Studio and Lichtblick register the Map panel as "map" ("Map" is an unknown panel)
    panels = {k.split("!")[0] for k in layout["configById"]}
    assert panels == {"3D", "Plot", "map"}, panels
    assert "map!swarm" in json.dumps(layout["layout"])
