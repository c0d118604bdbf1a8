"""A mission as a GeoJSON FeatureCollection (RFC 7946: WGS84 longitude, latitude), as a GIS
draws it: each feature a Point whose `properties.role` says what it is,
  depot   where every sub-swarm starts and returns (exactly one),
  target  (the default role) with demand, value, hidden as in a YAML mission,
  threat  with name, antenna_height, detect_radius, kill_radius, lethality, hidden;
  search_area  with radius_m (where targets of opportunity are expected);
and the rest of the mission (name, vehicles, subswarm_uavs, weights, router, simulation,
adaptive, ...) in the collection's own top-level `properties`, keyed as in a YAML mission.
It becomes the same mapping a YAML mission is, with lat/lon positions."""
import math

SOURCE_KEY = "_source"        # where an entry came from, for errors (popped by the loader)
ROLES = ("depot", "target", "threat", "search_area")
TARGET_FIELDS = ("demand", "value", "hidden")
THREAT_FIELDS = ("name", "antenna_height", "detect_radius", "kill_radius", "lethality", "hidden")
SEARCH_AREA_FIELDS = ("radius_m",)


class GeoJsonMissionError(ValueError):
    pass


def _point(feature, label):
    """(lon, lat) of a Point feature."""
    geometry = feature.get("geometry")
    if not isinstance(geometry, dict) or geometry.get("type") != "Point":
        kind = geometry.get("type") if isinstance(geometry, dict) else type(geometry).__name__
        raise GeoJsonMissionError(f"{label}: geometry must be a Point, got {kind}")
    coords = geometry.get("coordinates")
    if (not isinstance(coords, list) or len(coords) not in (2, 3)
            or any(isinstance(c, bool) or not isinstance(c, (int, float)) or not math.isfinite(c) for c in coords)):
        raise GeoJsonMissionError(f"{label}: coordinates must be [longitude, latitude] in degrees, got {coords!r}")
    return float(coords[0]), float(coords[1])


def mission_from_geojson(doc: dict, where: str) -> dict:
    """The mission mapping of a FeatureCollection; GeoJsonMissionError naming the feature."""
    if doc.get("type") != "FeatureCollection" or not isinstance(doc.get("features"), list):
        raise GeoJsonMissionError(f"{where}: a GeoJSON mission must be a FeatureCollection with a features list")
    settings = doc.get("properties") or {}
    if not isinstance(settings, dict):
        raise GeoJsonMissionError(f"{where}: properties: expected the mission's settings as a mapping")
    for key in ("depot", "targets", "threats", "search_areas"):
        if key in settings:
            raise GeoJsonMissionError(f"{where}: properties.{key}: give it as features (role {key.rstrip('s')})")
    out = dict(settings)
    depots, targets, threats, areas = [], [], [], []
    for k, feature in enumerate(doc["features"]):
        label = f"{where}: features[{k}]"
        if not isinstance(feature, dict) or feature.get("type") != "Feature":
            raise GeoJsonMissionError(f"{label}: expected a GeoJSON Feature")
        props = feature.get("properties") or {}
        if not isinstance(props, dict):
            raise GeoJsonMissionError(f"{label}: properties: expected a mapping")
        if feature.get("id") is not None or props.get("name") is not None:
            label += f" ({props.get('name', feature.get('id'))})"
        role = props.get("role", "target")
        if role not in ROLES:
            raise GeoJsonMissionError(f"{label}: properties.role: {role!r} is not one of {', '.join(ROLES)}")
        lon, lat = _point(feature, label)
        entry = {"lat": lat, "lon": lon}
        # the loader's errors name the feature (its `where` carries the mission file already)
        source = label[len(where) + 2:]
        allowed = {"depot": (), "target": TARGET_FIELDS, "threat": THREAT_FIELDS,
                   "search_area": SEARCH_AREA_FIELDS}[role]
        for key, value in props.items():
            if key == "role" or (key == "name" and role != "threat"):
                continue
            if key not in allowed:
                raise GeoJsonMissionError(f"{label}: properties.{key}: not a field of a {role} "
                                          f"(fields: {', '.join(allowed) or 'none'})")
            entry[key] = value
        if role == "depot":
            depots.append(dict(entry, **{SOURCE_KEY: source}))
        elif role == "target":
            targets.append(dict(entry, **{SOURCE_KEY: source}))
        elif role == "search_area":
            areas.append(dict(entry, **{SOURCE_KEY: source}))
        else:
            threats.append(entry)
    if len(depots) != 1:
        raise GeoJsonMissionError(f"{where}: expected exactly one feature with properties.role depot, got {len(depots)}")
    out["depot"], out["targets"] = depots[0], targets
    if threats:
        out["threats"] = threats
    if areas:
        out["search_areas"] = areas
    return out
