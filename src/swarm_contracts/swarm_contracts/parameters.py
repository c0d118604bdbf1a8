"""A node's parameters from the dataclass of the code that uses them: each field's default and
description written once (setting(default, text)), the node's table derived from it
(table), declared with descriptors and read back into the dataclass (declare). ROS-free but
for declare."""
import dataclasses
from dataclasses import field, fields


def setting(default, text: str):
    """A dataclass field that is a node parameter: its default and its description."""
    if isinstance(default, list | dict):
        return field(default_factory=lambda: type(default)(default), metadata={"text": text})
    return field(default=default, metadata={"text": text})


def defaults(cls) -> dict:
    """name -> default of every field of `cls` (a list for a tuple, as ROS parameters take it)."""
    out = {}
    for f in fields(cls):
        value = f.default if f.default is not dataclasses.MISSING else f.default_factory()
        out[f.name] = list(value) if isinstance(value, tuple) else value
    return out


def table(cls, prefix: str = "") -> dict:
    """The parameter table of `cls`: {prefix + name: (default, description)}."""
    values = defaults(cls)
    return {prefix + f.name: (values[f.name], f.metadata.get("text", "")) for f in fields(cls)}


def declare(node, cls, prefix: str = ""):
    """Declare every field of `cls` as a parameter of `node` (ParameterDescriptor with its
    description) and return `cls` built from the values the node was given."""
    from rcl_interfaces.msg import ParameterDescriptor
    values = {}
    for name, (default, text) in table(cls, prefix).items():
        node.declare_parameter(name, default, ParameterDescriptor(description=text))
        values[name[len(prefix):]] = node.get_parameter(name).value
    kinds = {f.name: f.type for f in fields(cls)}
    return cls(**{k: tuple(v) if kinds[k] in (tuple, "tuple") else v for k, v in values.items()})


def declare_overrides(node, cls, prefix: str, what: str) -> dict:
    """Declare every field of `cls` as `prefix + name` without a default (a value the node may
    be given to override `what`, whose defaults are cls's own) and return {name: value} of the
    ones given."""
    from rcl_interfaces.msg import ParameterDescriptor
    from rclpy.exceptions import ParameterUninitializedException
    from rclpy.parameter import Parameter
    kinds = {int: Parameter.Type.INTEGER, float: Parameter.Type.DOUBLE, str: Parameter.Type.STRING,
             bool: Parameter.Type.BOOL}
    out = {}
    for f in fields(cls):
        kind = kinds[type(f.default)]
        name = prefix + f.name
        node.declare_parameter(name, kind, ParameterDescriptor(description=f"overrides {what}.{f.name} "
                                                                           f"(default: {f.default!r})"))
        try:
            out[f.name] = node.get_parameter(name).value
        except ParameterUninitializedException:
            continue
    return out
