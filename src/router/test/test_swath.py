"""A path's costs as a sub-swarm's formation flies it (router.swath): the slots' tracks
around the reference, measured by the flown rule."""
import numpy as np
import pytest

from path_planner.problem import Surface, Weights
from router.flown import track_measures
from router.mission import MissionError
from router.swath import FormationVehicle, store_triplet, swath_measures, triplet_costs
from router.triplets import TripletCache
from uav_agent.formation import Formation

CELL = 100.0
N = 120


def flat(detect=None):
    z = np.zeros((N, N))
    return Surface(z, np.zeros((N, N)) if detect is None else detect, np.zeros((N, N)), np.ones((N, N)),
                   cell_size=CELL)


@pytest.fixture(scope="module")
def vehicle():
    return FormationVehicle.for_mission(Formation(NumInitUavs=16, swarmWidth=4, swarmHeight=1), [16])


def test_a_straight_swath_flies_the_references_metres_and_counts_a_stripe_under_its_lanes(vehicle):
    """Worked by hand on a straight leg east along y = 6040 m (no slot on a cell boundary):
    every slot flies parallel to the reference, so as many metres; a stripe of seen cells one
    row wide (y 6000-6100 m), lying under some of the formation's lanes, is crossed cell by
    cell by exactly the slots in that row."""
    from uav_agent import model as m
    y = 6040.0
    table, end, fore, lane = vehicle.fly([(2000.0, y), (9000.0, y)], [False, False], from_depot=False)
    ref = table[:end]
    flown = float(np.hypot(np.diff(ref[:, m.R_X]), np.diff(ref[:, m.R_Y])).sum())
    assert np.ptp(ref[:, m.R_Y]) < 1e-6                     # the reference flies the row
    row_y = 6000.0                                            # the stripe's row: the centre line's
    in_stripe = [(y + lane_m) // CELL == row_y // CELL for lane_m in lane]
    assert 0 < sum(in_stripe) < len(lane)                    # under some lanes, not all
    detect = np.zeros((N, N))
    detect[N - 1 - int(row_y // CELL), :] = 1.0
    length, climb, seen, _, hidden = swath_measures(flat(detect), table, 0, end, fore, lane)
    assert length == pytest.approx(flown, rel=1e-9)
    assert climb == 0.0
    cells_along = (ref[-1, m.R_X] - ref[0, m.R_X]) / CELL    # cells a slot crosses along the row, +-1
    assert abs(seen - sum(in_stripe) / len(lane) * cells_along) <= 1.0 + 1e-9
    assert abs(hidden - cells_along) <= 2.0                  # hideability 1 in every cell entered


def test_risk_under_an_outer_lane_counts_where_the_centre_line_sees_none(vehicle):
    # a detect stripe along the route, beside its centre line, under the formation's outer lanes
    width = float(np.ptp(vehicle.body[:, 1]))
    assert width > CELL                            # the formation is wider than a cell
    detect = np.zeros((N, N))
    centre_row = N - 1 - int(6000.0 // CELL)
    side = int(np.ceil(0.5 * width / CELL))        # rows just inside the outer lane on the left
    detect[centre_row - side: centre_row - side + 1, :] = 1.0
    surface = flat(detect)
    full, half, cost, risk, half_risk = triplet_costs(vehicle, surface, Weights(), [(2000.0, 6000.0), (6000.0, 6000.0),
                                                                                   (10000.0, 6000.0)],
                                                      1, from_depot=False, end_is_target=True)
    centre = track_measures(np.array([[[2000.0, 6000.0]], [[10000.0, 6000.0]]]), np.ones((2, 1), bool), surface)[0]
    assert centre[2] == 0.0                        # the centre line crosses no stripe cell
    assert risk > 0.0 and half_risk > 0.0          # some slots fly over it
    assert full == pytest.approx(cost + risk) and 0.0 < half < full
    assert half == pytest.approx(0.5 * full, rel=0.15)     # the half from the mid target on


def test_a_planned_triplet_keeps_the_planners_costs_for_one_vehicle_and_the_formations_otherwise(vehicle):
    surface = flat()
    waypoints = [(2000.0, 6000.0, 0.0), (6000.0, 6000.0, 0.0), (6000.0, 9000.0, 0.0)]
    single, formation = TripletCache("", {}), TripletCache("", {})
    planner = (10.0, 5.0, 8.0, 2.0, 1.0)
    store_triplet(single, (1, 2, 3), waypoints, 1, planner, [(8.0, 2.0)], None, surface, Weights())
    store_triplet(formation, (1, 2, 3), waypoints, 1, planner, [(8.0, 2.0)], vehicle, surface, Weights())
    assert (single.get((1, 2, 3))["full"], single.get((1, 2, 3))["half"]) == (10.0, 5.0)
    entry = formation.get((1, 2, 3))
    # it overflies the mid target at a right angle and rejoins, and flies on until its last slot
    # is past the end: more metres than the polyline's 7 km; hideability 1 a cell entered
    assert 7000.0 < entry["cost"] < 8500.0, entry
    assert 70 <= entry["risk"] <= 0.02 * entry["cost"], entry
    assert entry["full"] == pytest.approx(entry["cost"] + entry["risk"])
    assert entry["waypoints"] == waypoints and entry["front"] == [[8.0, 2.0]]


def test_a_formations_description_keys_the_cache_and_bad_formations_are_refused():
    narrow = FormationVehicle.for_mission(Formation(NumInitUavs=16, swarmWidth=2, swarmHeight=1), [16])
    wide = FormationVehicle.for_mission(Formation(NumInitUavs=16, swarmWidth=8, swarmHeight=1), [16])
    assert narrow.describe() != wide.describe()
    assert wide.turn_radius_m() > narrow.turn_radius_m()     # the wider formation turns wider
    with pytest.raises(MissionError, match="rules: slot"):
        FormationVehicle.for_mission(Formation(NumInitUavs=16, rules="thesis"), [16])
    with pytest.raises(MissionError, match="no sub-swarm"):
        FormationVehicle.for_mission(Formation(NumInitUavs=16), [0, 0])
