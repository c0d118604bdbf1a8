"""The one reader of ROS 2 parameter files (`--params-file` YAML) for the cores that take the
same files as the nodes: config/terrain.yaml, planner.yaml, formation.yaml (no rclpy)."""
import yaml


class ParamsFileError(ValueError):
    """A parameter file that cannot be read, with the file named."""


def parse_parameters(text: str, where: str, node_name: str = None) -> dict:
    """The ros__parameters of `node_name`'s section of the YAML `text`, else of `/**`, else of
    the first section."""
    try:
        doc = yaml.safe_load(text) or {}
    except yaml.YAMLError as exc:
        raise ParamsFileError(f"{where}: not valid YAML ({exc})") from None
    if not isinstance(doc, dict):
        raise ParamsFileError(f"{where}: expected node sections with ros__parameters")
    section = (doc.get(node_name) if node_name else None) or doc.get("/**") or next(iter(doc.values()), {})
    params = section.get("ros__parameters") if isinstance(section, dict) else None
    if not isinstance(params, dict):
        raise ParamsFileError(f"{where}: no ros__parameters section")
    return dict(params)


def read_parameters(path: str, node_name: str = None) -> dict:
    """parse_parameters of the file at `path`."""
    try:
        with open(path) as handle:
            text = handle.read()
    except OSError as exc:
        raise ParamsFileError(f"parameter file {path}: {exc.strerror}") from None
    return parse_parameters(text, f"parameter file {path}", node_name)
