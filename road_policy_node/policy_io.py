"""Saving and loading driving policies without pickles.

SB3's ``.zip`` stores spaces and schedules with cloudpickle, which runs code on load. A shipped or
evaluated policy is therefore a plain ``torch.save`` of the policy's state_dict plus plain-type
metadata (scenario, network sizes, how it was made), loaded with ``weights_only=True`` and rebuilt
from the scenario's spaces.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import torch

from msgs_json.vocabulary import SCENARIOS
from road_runtime import atomic

FORMAT = "road-policy/1"


class PolicyFileError(RuntimeError):
    pass


def save_policy(model, path: Path, metadata: dict) -> str:
    """Write ``model.policy``'s weights and ``metadata``; returns the file's sha256."""
    from road_policy_node.attention import EgoAttentionExtractor

    state = {k: v.detach().cpu() for k, v in model.policy.state_dict().items()}
    net_arch = model.policy.net_arch
    # Read off the network itself, so the file cannot claim a network it does not hold.
    policy_net = "attention" if isinstance(model.policy.features_extractor, EgoAttentionExtractor) else "mlp"
    atomic.torch_save({"format": FORMAT, "state_dict": state,
                       "metadata": {**metadata, "policy_net": policy_net,
                                    "share_extractor": bool(model.policy.share_features_extractor),
                                    "net_arch": dict(net_arch) if isinstance(net_arch, dict) else list(net_arch)}},
                      path)
    return atomic.sha256(path)


class LoadedPolicy:
    """A deterministic (by default) driving policy: observation array -> action index."""

    def __init__(self, policy, metadata: dict, features: tuple = ()):
        self.policy = policy
        self.metadata = metadata
        self.features = tuple(features)
        """The observation table's columns the policy was trained on (turn signals or not)."""

    def act(self, observation: np.ndarray, deterministic: bool = True) -> int:
        """The network's action for a flat observation: a map action, or a plan's hold for a plan policy."""
        action, _ = self.policy.predict(np.asarray(observation, dtype=np.float32), deterministic=deterministic)
        return int(action)

    @property
    def plans(self) -> bool:
        """Whether the policy chooses a plan per episode (road_policy_node.plans) rather than an action per step."""
        return self.metadata.get("action", "step") == "plan"

    def driver(self, deterministic: bool = True):
        """``act(road/observation payload) -> the map's action index`` for one stream of episodes:
        the network's action itself, or for a plan policy the chosen plan's action at this step."""
        from road_policy_node.graph_env import flat_observation

        if self.plans:
            from road_policy_node.plans import PlanDriver

            return PlanDriver(lambda flat: self.act(flat, deterministic)).act
        return lambda observation: self.act(flat_observation(observation), deterministic)


def load_policy(path: str | Path) -> LoadedPolicy:
    from stable_baselines3.common.policies import ActorCriticPolicy

    from road_policy_node.attention import POLICY_NETS, policy_kwargs
    from road_policy_node.graph_env import observation_layout, scenario_spaces

    path = Path(path)
    if not path.is_file():
        raise PolicyFileError(f"policy file {path} does not exist")
    try:
        saved = torch.load(path, map_location="cpu", weights_only=True)
    except Exception as exc:
        raise PolicyFileError(f"policy file {path} is not a readable torch file: {exc}") from exc
    if not isinstance(saved, dict) or saved.get("format") != FORMAT:
        raise PolicyFileError(f"policy file {path} is not a {FORMAT} file")
    metadata = saved.get("metadata")
    if not isinstance(metadata, dict) or metadata.get("scenario") not in SCENARIOS \
            or not isinstance(metadata.get("net_arch"), (list, dict)):
        raise PolicyFileError(f"policy file {path} has no metadata naming its scenario and network")
    # Files written before the attention extractor existed are MLP policies.
    policy_net = metadata.get("policy_net", "mlp")
    if policy_net not in POLICY_NETS:
        raise PolicyFileError(f"policy file {path} names an unknown policy_net {policy_net!r}; expected one of {POLICY_NETS}")
    turn_signals = metadata.get("turn_signals", False)  # files from before the setting observed none
    if not isinstance(turn_signals, bool):
        raise PolicyFileError(f"policy file {path} has turn_signals={turn_signals!r}; expected true or false")
    observation_space, action_space = scenario_spaces(metadata["scenario"], turn_signals)
    action = metadata.get("action", "step")  # files from before plans chose an action per step
    if action == "plan":
        from road_policy_node.plans import plan_space

        max_hold = metadata.get("max_hold")
        if not isinstance(max_hold, int) or max_hold < 1:
            raise PolicyFileError(f"policy file {path} is a plan policy with max_hold={max_hold!r}; expected an integer >= 1")
        action_space = plan_space(max_hold)
    elif action != "step":
        raise PolicyFileError(f"policy file {path} names an unknown action {action!r}; expected step or plan")
    vehicles, features = observation_layout(metadata["scenario"], turn_signals)
    policy = ActorCriticPolicy(observation_space, action_space, lr_schedule=lambda _: 0.0,
                               **policy_kwargs(policy_net, metadata["net_arch"], vehicles, list(features),
                                               share_extractor=bool(metadata.get("share_extractor", True))))
    try:
        policy.load_state_dict(saved["state_dict"])
    except RuntimeError as exc:
        raise PolicyFileError(f"policy file {path} does not fit the {metadata['scenario']} policy: {exc}") from exc
    policy.set_training_mode(False)
    return LoadedPolicy(policy, metadata, features)
