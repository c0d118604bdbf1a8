"""The channel model of the leads' radio (uav_agent.channel): range, the terrain's line of
sight, seeded losses, relays, delays, and the comms section's checks."""
import numpy as np

from terrain_server.grid import Grid
from uav_agent.channel import GROUND, Channel, Comms, line_of_sight

GRID = Grid(rows=40, cols=40, cell_size=100.0)


def ridge():
    """Flat ground at 0 m with a 500 m ridge along x = 2000 m (columns 20-21)."""
    z = np.zeros((40, 40))
    z[:, 20:22] = 500.0
    return z


def test_a_ridge_blocks_the_line_of_sight_that_altitude_clears():
    z = ridge()
    assert not line_of_sight(z, GRID, (500.0, 2000.0, 200.0), (3500.0, 2000.0, 200.0))
    assert line_of_sight(z, GRID, (500.0, 2000.0, 800.0), (3500.0, 2000.0, 800.0))
    assert line_of_sight(z, GRID, (500.0, 500.0, 200.0), (1500.0, 3500.0, 200.0))      # both on one side


def test_the_earth_curves_under_a_long_link():
    flat = Grid(rows=10, cols=2000, cell_size=100.0)
    z = np.zeros((10, 2000))
    # 150 km at 100 m: the 4/3-earth bulge at the middle is 0.75 x 75 km^2 / 2R = 331 m
    assert not line_of_sight(z, flat, (0.0, 500.0, 100.0), (150000.0, 500.0, 100.0))
    assert line_of_sight(z, flat, (0.0, 500.0, 400.0), (150000.0, 500.0, 400.0))


def test_links_need_range_and_sight_and_relays_carry_a_message_on():
    z = ridge()
    los = lambda a, b: line_of_sight(z, GRID, a, b)      # noqa: E731
    nodes = {0: (500.0, 2000.0, 200.0), 1: (3500.0, 2000.0, 200.0), 2: (2000.0, 3900.0, 700.0),
             GROUND: (500.0, 100.0, 2.0)}
    channel = Channel(Comms(range_m=3000.0, relay=True), los)
    links = channel.links(nodes)
    assert 1 not in links[0]                              # behind the ridge
    assert links[0] >= {2} and links[1] >= {2}            # both see the one above the ridge
    assert channel.deliver(7, 0, nodes) == {2: 8, 1: 9, GROUND: 8}    # 1 through 2, a hop a round
    alone = Channel(Comms(range_m=3000.0, relay=False), los).deliver(7, 0, nodes)
    assert 1 not in alone and alone[2] == 8
    assert channel.diameter(nodes) == 3                   # the ground to 1: over 0, then 2
    chain = {a: (a * 1000.0, 0.0, 100.0) for a in range(5)}
    assert Channel(Comms(range_m=1500.0, line_of_sight=False)).diameter(chain) == 4
    assert Channel(Comms(range_m=1500.0, line_of_sight=False, relay=False)).diameter(chain) == 1
    draws = [Channel(Comms(range_m=1e6, loss=0.5, relay=False)).deliver(0, 0, chain, key=(k,)) for k in range(2)]
    assert draws[0] != draws[1]                            # another exchange, other draws


def test_losses_are_drawn_from_the_seed_and_delays_round_up():
    nodes = {a: (a * 1000.0, 0.0, 100.0) for a in range(6)}
    lossy = Comms(range_m=1e6, loss=0.3, seed=4, relay=False, delay_s=1.2, round_s=0.5)
    first = [Channel(lossy).deliver(r, 0, nodes) for r in range(200)]
    again = [Channel(lossy).deliver(r, 0, nodes) for r in range(200)]
    assert first == again                                 # the batch engine and the graph draw alike
    got = sum(len(d) for d in first) / (200 * 5)
    assert 0.62 < got < 0.78                              # about 70 % of the single hops arrive
    assert all(at == r + 3 for r, d in enumerate(first) for at in d.values())   # 1.2 s in 0.5 s rounds: 3


def test_the_comms_section_is_checked():
    assert Comms().problems() == []
    bad = Comms(range_m=-1.0, loss=1.0, delay_s=-2.0, round_s=0.0).problems()
    assert [field for field, _ in bad] == ["range_m", "loss", "delay_s", "round_s"]
