"""How far a policy could get: per seed, does some simple plan arrive, with hindsight?

A trained policy's success rate means little without a reference for what the map allows. This
module replays each simulator seed under open-loop plans, "always FASTER" first, then "hold for
k decisions (SLOWER or IDLE), then FASTER", k = 1..``max_hold``, and stops at the first plan that
arrives. Every plan starts from the seed's same traffic. It stays the same until the ego's actions change
it; after that, later spawns may differ too (highway-env skips a spawn near another vehicle, which
shifts its random draws). The share of seeds some plan solves is what a policy that only chose
*when* to go could reach if it could try each wait and keep the one that worked. It is a reference, not a bound: a real policy does not know the future, but it may
do things these plans do not (go, then brake). "Always FASTER" is the policy that never waits.

Why it exists: at the intersection the trained policies and a scripted always-FASTER driver
drove identically on 100 held-out seeds (docs/experiments.md); this says how much room there was.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

from road_policy_node.behaviour import proportion

HOLD_ACTIONS = ("SLOWER", "IDLE")


@dataclass
class SeedHindsight:
    seed: int
    always_faster: str
    """Outcome of FASTER at every decision."""
    solved_by: str | None
    """The first plan that arrived: 'FASTER', '<SLOWER|IDLE>x<k>', or None."""
    plans_tried: int


def plan_actions(max_hold: int) -> list[tuple[str, int]]:
    """(hold action, decisions held) in the order tried: never waiting first, then ever longer holds."""
    return [("FASTER", 0)] + [(hold, k) for k in range(1, max_hold + 1) for hold in HOLD_ACTIONS]


def run_plan(session, seed: int, hold: str, decisions: int) -> str:
    """Outcome of holding ``hold`` for ``decisions`` decisions, then FASTER, on ``seed``."""
    from road_policy_node.plans import plan_action

    result = session.reset(0, seed=seed)
    names = result.observation["action_names"]
    step = 0
    while result.episode_end is None:
        result = session.step(plan_action(decisions, step, names, hold_action=hold))
        step += 1
    return result.episode_end["outcome"]


def probe_seed(session, seed: int, max_hold: int) -> SeedHindsight:
    plans = plan_actions(max_hold)
    always_faster = None
    for tried, (hold, decisions) in enumerate(plans, start=1):
        outcome = run_plan(session, seed, hold, decisions)
        if always_faster is None:
            always_faster = outcome
        if outcome == "arrival":
            label = "FASTER" if decisions == 0 else f"{hold}x{decisions}"
            return SeedHindsight(seed, always_faster, label, tried)
    return SeedHindsight(seed, always_faster, None, len(plans))


def summarise(records: list[SeedHindsight]) -> dict:
    holds: dict[str, int] = {}
    for record in records:
        if record.solved_by and record.solved_by != "FASTER":
            holds[record.solved_by] = holds.get(record.solved_by, 0) + 1
    return {
        "always_faster_arrives": proportion(sum(r.always_faster == "arrival" for r in records), len(records)),
        "some_plan_arrives": proportion(sum(r.solved_by is not None for r in records), len(records)),
        "solved_only_by_waiting": holds,
    }


def write_report(scenario: str, episodes: int, seed: int, out, core: str = "fast", duration: float = 0.0,
                 max_hold: int = 6, progress: bool = True, ego_origin: str = "south") -> list:
    """Probe ``episodes`` seeds from ``seed``; write ``hindsight_<scenario>.{json,md}`` into ``out``."""
    from pathlib import Path

    from road_runtime import atomic
    from road_runtime.progress import progress_over
    from road_sim_node.session import SimConfig, SimSession

    if episodes < 1 or max_hold < 1:
        raise ValueError(f"episodes={episodes} and max_hold={max_hold} are invalid: expected both >= 1")
    session = SimSession(SimConfig(scenario=scenario, core=core, duration=duration, ego_origin=ego_origin,
                                   frame_every=0))  # no frames used
    records = [probe_seed(session, seed + k, max_hold)
               for k in progress_over(range(episodes), desc=f"hindsight {scenario}", unit="seed",
                                      enabled=progress)]
    summary = summarise(records)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    stem = out / f"hindsight_{scenario}"
    atomic.write_json(stem.with_suffix(".json"), {
        "scenario": scenario, "seed": seed, "episodes": episodes, "core": core, "duration": duration,
        "ego_origin": ego_origin,
        "max_hold": max_hold, "summary": summary, "seeds": [asdict(r) for r in records]})
    faster, some = summary["always_faster_arrives"], summary["some_plan_arrives"]
    length = f"{duration:g} s" if duration else "the scenario's own"
    text = "\n".join([
        f"# Hindsight: what timing alone allows ({scenario})", "",
        f"{episodes} simulator seeds {seed}-{seed + episodes - 1}, episode length {length}. Per seed: FASTER at every "
        f"decision, then hold SLOWER or IDLE for 1-{max_hold} decisions and FASTER after, until a plan arrives.", "",
        "| reference | arrives | 95 % interval |", "|---|---|---|",
        f"| always FASTER | {faster['k']}/{faster['n']} ({faster['rate']:.0%}) | {faster['low']:.0%}-{faster['high']:.0%} |",
        f"| best plan per seed, with hindsight | {some['k']}/{some['n']} ({some['rate']:.0%}) | "
        f"{some['low']:.0%}-{some['high']:.0%} |", "",
        "Seeds only a wait solves, by the first plan that arrived: "
        + (", ".join(f"{plan} {count}" for plan, count in sorted(summary["solved_only_by_waiting"].items())) or "none"),
        ""])
    atomic.write_bytes(stem.with_suffix(".md"), text.encode())
    return [stem.with_suffix(".json"), stem.with_suffix(".md")]
