"""An auction among the leads (no ROS): CBBA (router.cbba) round by round over a channel
model (uav_agent.channel), until every lead is settled. Each round every lead reads the
messages the channel delivered to it for that round (in the senders' order, so that the
batch engine and the graph agree), drops the bids of leads it has not heard of for too
long, builds its bundle, and sends its state when it changed or a heartbeat is due (or every
round, full_broadcast: the plain CBBA the event-driven one is measured against). A lead is
settled when nothing it knows changed for `settle_rounds` rounds."""
from dataclasses import dataclass, field

from .cbba import Lead


@dataclass
class Auction:
    rounds: int = 0                               # rounds until every lead was settled (or the cap)
    converged: int = 0                            # the last round a lead's bids, winners or bundle changed
    settled: bool = False
    messages: int = 0                             # messages the leads sent
    delivered: int = 0                            # deliveries the channel made (a message, a receiver)
    routes: dict = field(default_factory=dict)    # lead -> the mission's target ids in flying order
    conflicts: list = field(default_factory=list)  # target ids two leads both keep
    heard: dict = field(default_factory=dict)     # lead -> [(round, sender)] of every message it took in


def settle_bound(leads: int) -> int:
    """Rounds without change after which a lead takes the allocation as settled: twice the
    largest possible network diameter (a chain of every lead) and a margin."""
    return 2 * max(1, leads - 1) + 4


def run_auction(leads: dict, channel, positions: dict, max_rounds=400, settle_rounds=None,
                full_broadcast=False, gossip=None, key=()) -> Auction:
    """leads: agent -> cbba.Lead; positions: node -> (x, y, z) of every node of the network
    (the leads and the ground station) for the channel's links. gossip, if given, rides on
    every message: gossip.payload(agent) what the sender knows beyond its bids (targets found
    or reached, threats seen), gossip.merge(receiver, sender, round, payload) taken in by a
    receiver, which returns the task indices it now knows to be open (its lead's `eligible`).
    key: the channel's draw key of this auction (uav_agent.channel.Channel.deliver)."""
    settle_rounds = settle_rounds or settle_bound(len(leads))
    inbox = {}                                   # round -> [(receiver, message)]
    out = Auction()
    order = sorted(leads)
    for a in order:
        leads[a].start_auction()
    for r in range(1, max_rounds + 1):
        for a in order:
            leads[a].next_round()
        for receiver, msg in sorted(inbox.pop(r, []), key=lambda item: (item[0], item[1]["sender"])):
            if receiver in leads:
                if gossip is not None:
                    leads[receiver].eligible = gossip.merge(receiver, msg["sender"], r, msg["gossip"])
                leads[receiver].receive(msg)
        for a in order:
            lead = leads[a]
            lead.drop_silent()
            lead.build()
        for a in order:
            lead = leads[a]
            if not (full_broadcast or lead.wants_to_send()):
                continue
            msg = lead.message()
            msg["fresh"] = lead.dirty             # what it knows changed since its last message (not a heartbeat)
            if gossip is not None:
                msg["gossip"] = gossip.payload(a)
            lead.sent()
            out.messages += 1
            for receiver, at in channel.deliver(r, a, positions, key).items():
                if receiver in leads:
                    inbox.setdefault(at, []).append((receiver, msg))
                    out.delivered += 1
        out.rounds = r
        if any(leads[a].unchanged == 0 for a in order):
            out.converged = r
        # settled: every lead takes the allocation as settled, and no news is on its way
        # (heartbeats, which repeat what their receivers had, are not news)
        if all(leads[a].settled(settle_rounds) for a in order) and \
                not any(msg["fresh"] for at, queued in inbox.items() if at > r for _, msg in queued):
            out.settled = True
            break
    out.routes = {a: leads[a].route() for a in order}
    owners = {}
    for a, route in out.routes.items():
        for t in route:
            owners.setdefault(t, []).append(a)
    out.conflicts = sorted(t for t, who in owners.items() if len(who) > 1)
    out.heard = {a: list(leads[a].log) for a in order}
    return out


def leads_of(bidders, tasks, frozen=None, **options) -> dict:
    """agent -> a fresh cbba.Lead for each Bidder (their agents the bidders' own), frozen:
    agent -> task indices it keeps (CBBA-PR)."""
    agents = tuple(sorted(b.agent for b in bidders))
    frozen = frozen or {}
    return {b.agent: Lead(b, tasks, agents, tuple(frozen.get(b.agent, ())), **options) for b in bidders}
