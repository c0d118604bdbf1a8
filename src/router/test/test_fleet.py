"""The fleet as a hard constraint over many random missions: the router's GA (the triplet
oracle path the node runs) never returns more routes than the mission has sub-swarms."""
from router.fleet_fuzz import fleet_fuzz

MISSIONS = 300


def test_routes_never_outnumber_the_subswarms():
    counts = fleet_fuzz(MISSIONS)
    assert counts["routes_over_subswarms"] == 0, counts
    assert counts["infeasible"] == 0, counts
    assert counts["fleet_exactly_full"] > 0          # the tight case is in the sample
