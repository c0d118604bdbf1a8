"""The take-off plan chosen for its odds (`router.choose: expected_value` or `quantile`): the
router's candidate plans, its GVR on the mission with its risk weights (delta, lambda_kill,
omega) scaled by each of RISK_SCALES, each flown by the batch engine on `router.choose_draws`
draws of the mission's stochastic parts (attrition seeds of their own, the mission's events),
the one with the best mean (or quantile) of value served kept; ties go to the mission's own
weights (scale 1). The launcher makes the choice before the graph starts and gives every node
the chosen mission; the batch engine makes the same one (load_inputs), so graph == batch."""
from dataclasses import dataclass, field, replace

import numpy as np

RISK_SCALES = (0.3, 1.0, 3.0)       # the candidates: the mission's risk weights times these
CHOICE_STREAM = 7919                # the choosing draws' seeds: a stream apart from the flights'


@dataclass
class Choice:
    scale: float                    # the chosen candidate's risk scale (1: the mission's own weights)
    mission: object                 # the chosen mission (its weights scaled, router.choose: cost)
    take_off: tuple                 # its take-off plan
    by: str                         # expected_value or quantile (its quantile)
    candidates: list = field(default_factory=list)   # dict(scale, score, value_mean, value_quantile, ...)

    def summary(self) -> dict:
        return dict(by=self.by, chosen_scale=self.scale, candidates=self.candidates)


def policy_of(mission) -> str:
    """The batch policy that flies the mission as the graph would."""
    if not mission.adaptive.replan:
        return "frozen"
    return "consensus" if mission.adaptive.allocation == "consensus" else "adaptive"


def candidate(mission, scale):
    w = mission.weights
    weights = replace(w, delta=w.delta * scale, lambda_kill=w.lambda_kill * scale, omega=w.omega * scale)
    return replace(mission, weights=weights, router=replace(mission.router, choose="cost"))


def choosing_seed(mission, k) -> int:
    return int(np.random.SeedSequence([mission.adaptive.seed, CHOICE_STREAM, k]).generate_state(1)[0] % (2 ** 31 - 1))


def values_served(inputs, mission, seeds) -> list:
    """Value served by `mission` (inputs' take-off plan made for it) on each attrition seed."""
    from .adaptive import fly
    policy = policy_of(mission)
    out = []
    for seed in seeds:
        drawn = replace(mission, adaptive=replace(mission.adaptive, seed=int(seed)))
        out.append(fly(replace(inputs, mission=drawn), policy).value_served)
    return out


def choose_plan(inputs, say=None) -> Choice:
    """The candidate take-off plan with the best score on the mission's draws (inputs: the
    mission's, with router.choose set)."""
    from .adaptive import take_off
    mission = inputs.mission
    router = mission.router
    seeds = [choosing_seed(mission, k) for k in range(router.choose_draws)]
    best = None
    rows = []
    for scale in RISK_SCALES:
        m = candidate(mission, scale)
        ci = replace(inputs, mission=m, take_off=None)
        take_off(ci)
        values = np.asarray(values_served(ci, m, seeds))
        quantile = float(np.quantile(values, router.choose_quantile))
        score = float(values.mean()) if router.choose == "expected_value" else quantile
        rows.append(dict(scale=scale, score=round(score, 4), value_mean=round(float(values.mean()), 4),
                         value_quantile=round(quantile, 4), draws=len(values),
                         subswarms_flying=len(ci.take_off[1])))
        if say:
            say(f"choice: risk weights x {scale:g}: value served mean {values.mean():.2f}, "
                f"q{router.choose_quantile:g} {quantile:.2f} over {len(values)} draws")
        better = best is None or score > best[0] + 1e-9 or (abs(score - best[0]) <= 1e-9 and scale == 1.0)
        if better:
            best = (score, scale, m, ci.take_off)
    by = router.choose if router.choose == "expected_value" else f"quantile {router.choose_quantile:g}"
    return Choice(best[1], best[2], best[3], by, rows)


def chosen_doc(doc: dict, chosen) -> dict:
    """The mission document with the chosen candidate mission's weights and router.choose:
    cost (what every node of the graph is given)."""
    import copy
    out = copy.deepcopy(doc)
    w = chosen.weights
    out["weights"] = dict(out.get("weights") or {}, delta=w.delta, lambda_kill=w.lambda_kill, omega=w.omega)
    out["router"] = dict(out.get("router") or {}, choose="cost")
    return out
