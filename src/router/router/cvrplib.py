"""Read CVRPLIB instances (.vrp, EUC_2D) and solutions (.sol)."""
from dataclasses import dataclass

import numpy as np


class InstanceError(ValueError):
    """A malformed instance file; the message names the file, line or section."""


@dataclass
class Instance:
    name: str
    capacity: int
    coords: np.ndarray      # (n + 1, 2), row 0 the depot
    demand: np.ndarray      # (n + 1,), demand[0] = 0

    @property
    def customers(self):
        return len(self.demand) - 1


def read_vrp(path) -> Instance:
    try:
        with open(path) as handle:
            lines = [line.strip() for line in handle]
    except OSError as exc:
        raise InstanceError(f"instance {path}: {exc.strerror}") from None
    header, sections, current = {}, {}, None
    for number, line in enumerate(lines, 1):
        if not line or line == "EOF":
            continue
        if line.endswith("_SECTION"):
            current = line
            sections[current] = []
        elif line[0].isdigit() or line[0] == "-":
            if current is None:
                raise InstanceError(f"instance {path}, line {number}: data before any _SECTION")
            sections[current].append((number, line.split()))
        elif ":" in line:
            key, value = (part.strip() for part in line.split(":", 1))
            header[key] = value
        else:
            raise InstanceError(f"instance {path}, line {number}: unexpected '{line}'")
    if header.get("EDGE_WEIGHT_TYPE", "EUC_2D") != "EUC_2D":
        raise InstanceError(f"instance {path}: EDGE_WEIGHT_TYPE {header['EDGE_WEIGHT_TYPE']} is not supported (EUC_2D only)")
    for key in ("DIMENSION", "CAPACITY"):
        if key not in header:
            raise InstanceError(f"instance {path}: missing {key}")
    dim = int(header["DIMENSION"])
    for sec in ("NODE_COORD_SECTION", "DEMAND_SECTION"):
        if len(sections.get(sec, [])) != dim:
            raise InstanceError(f"instance {path}: {sec} has {len(sections.get(sec, []))} rows, DIMENSION says {dim}")
    coords = np.zeros((dim, 2))
    demand = np.zeros(dim, np.int64)
    try:
        for _number, parts in sections["NODE_COORD_SECTION"]:
            coords[int(parts[0]) - 1] = float(parts[1]), float(parts[2])
        for _number, parts in sections["DEMAND_SECTION"]:
            demand[int(parts[0]) - 1] = int(parts[1])
    except (ValueError, IndexError):
        raise InstanceError(f"instance {path}, line {number}: cannot read '{' '.join(parts)}'") from None
    depot = int(sections.get("DEPOT_SECTION", [(0, ["1"])])[0][1][0])
    if depot != 1:   # put the depot first
        order = [depot - 1] + [i for i in range(dim) if i != depot - 1]
        coords, demand = coords[order], demand[order]
    capacity = int(header["CAPACITY"])
    if demand[1:].max() > capacity:
        raise InstanceError(f"instance {path}: a demand of {demand[1:].max()} exceeds the capacity {capacity}")
    return Instance(header.get("NAME", str(path)), capacity, coords, demand)


def read_sol(path):
    """Routes (lists of customer numbers, 1-based as in the file) and the stated cost."""
    routes, cost = [], None
    with open(path) as handle:
        for line in handle:
            if line.startswith("Route"):
                routes.append([int(v) for v in line.split(":", 1)[1].split()])
            elif line.startswith("Cost"):
                cost = float(line.split()[1])
    return routes, cost


def rounded_distances(coords):
    """CVRPLIB convention: each edge is the Euclidean distance rounded to the nearest integer."""
    diff = coords[:, None, :] - coords[None, :, :]
    return np.floor(np.hypot(diff[..., 0], diff[..., 1]) + 0.5)
