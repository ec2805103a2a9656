"""ROAD's fast simulation core: highway-env's models, the same episodes, fewer interpreter cycles.

``ENV_CLASSES`` maps a scenario to an environment class that behaves like the stock one in
``road_sim_node.envs`` (same random draws, same states to rounding, usually bit for bit) but steps
several times faster. Nothing in the installed highway-env package is modified: the fast classes
subclass highway-env's and are swapped in on each environment's own objects.
``road_sim_node.equivalence`` checks the claim on many episodes and measures the speed.
"""

from road_sim_node.fast_core.envs import ENV_CLASSES, FastRoadIntersectionEnv, FastRoadRoundaboutEnv

__all__ = ["ENV_CLASSES", "FastRoadIntersectionEnv", "FastRoadRoundaboutEnv"]
