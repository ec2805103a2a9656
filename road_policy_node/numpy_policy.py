"""The rollout's forward pass of ROAD's actor-critic in numpy: the same network, at a quarter of the cost.

A rollout runs the policy at batch 1 or 2, where each torch operation costs microseconds of
dispatch for nanoseconds of arithmetic: the ego-attention policy's forward took 1.3 ms, as much as
a third of a simulator step, and :class:`road_policy_node.per_simulator_ppo.PerSimulatorPPO`'s
learner runs it once per simulator step. :class:`NumpyActorCritic` reads the policy's weights (call
:meth:`refresh` after every update) and computes the action logits and the value with the same
arithmetic in float32 numpy (0.34 against 1.29 ms at batch 1 for the attention policy, measured in
one process). Tests hold it to the torch network's outputs.

It knows the modules ROAD's policies are made of (``road_policy_node.attention``'s extractor or
SB3's flatten, Linear layers with Tanh or ReLU); anything else is refused when it is built.
"""

from __future__ import annotations

import numpy as np
from stable_baselines3.common.torch_layers import FlattenExtractor
from torch import nn

from msgs_json.vocabulary import DESTINATION_FEATURES
from road_policy_node.attention import REQUIRED_FEATURES, EgoAttentionExtractor

_ACTIVATIONS = {nn.Tanh: np.tanh, nn.ReLU: lambda x: np.maximum(x, 0.0), nn.Identity: lambda x: x}


def _layers(module: nn.Module) -> list:
    """A Linear / activation stack as [(weight.T, bias) | activation function], weights copied."""
    modules = list(module) if isinstance(module, nn.Sequential) else [module]
    layers = []
    for each in modules:
        if isinstance(each, nn.Linear):
            layers.append((each.weight.detach().numpy().T.copy(), each.bias.detach().numpy().copy()))
        elif type(each) in _ACTIVATIONS:
            layers.append(_ACTIVATIONS[type(each)])
        else:
            raise TypeError(f"NumpyActorCritic does not know the module {type(each).__name__}")
    return layers


def _run(layers: list, x: np.ndarray) -> np.ndarray:
    for layer in layers:
        x = layer(x) if callable(layer) else x @ layer[0] + layer[1]
    return x


class _Attention:
    """EgoAttentionExtractor.forward (vehicle_tokens, encoder, ego attention, decoder) in numpy."""

    def __init__(self, extractor: EgoAttentionExtractor):
        self.extractor = extractor
        features = extractor.features
        extra = [name for name in features if name not in REQUIRED_FEATURES]
        order = [features.index(name) for name in (*REQUIRED_FEATURES, *extra)]
        self.order = None if order == list(range(len(features))) else order
        self.destination = ([len(REQUIRED_FEATURES) + extra.index(name) for name in DESTINATION_FEATURES]
                            if set(DESTINATION_FEATURES) <= set(extra) else None)
        self.refresh()

    def refresh(self) -> None:
        extractor, attention = self.extractor, self.extractor.attention
        self.encoder, self.decoder = _layers(extractor.encoder), _layers(extractor.decoder)
        size = attention.embed_dim
        weight, bias = attention.in_proj_weight.detach().numpy(), attention.in_proj_bias.detach().numpy()
        self.query = (weight[:size].T.copy(), bias[:size].copy())
        self.key_value = (weight[size:].T.copy(), bias[size:].copy())
        self.out = _layers(attention.out_proj)[0]
        self.heads = attention.num_heads

    def __call__(self, observations: np.ndarray) -> np.ndarray:
        extractor = self.extractor
        batch = observations.shape[0]
        table = observations.reshape(batch, extractor.vehicles, len(extractor.features))
        base = table if self.order is None else table[..., self.order]
        ego = base[:, :1]
        relative = base[..., 1:5] - ego[..., 1:5]
        along, across = relative[..., 0::2], relative[..., 1::2]
        cos_e, sin_e = ego[..., 5:6], ego[..., 6:7]
        forward, left = along * cos_e + across * sin_e, -along * sin_e + across * cos_e
        ego_frame = np.stack([forward, left], axis=-1).reshape(batch, -1, 4)
        presence = np.concatenate([np.ones((batch, 1), bool), base[:, 1:, 0] > 0.5], axis=1)
        parts = [base, ego_frame]
        if self.destination is not None:
            cos_d, sin_d = base[..., self.destination[0]], base[..., self.destination[1]]
            parts.append(np.stack([cos_d * cos_e[..., 0] + sin_d * sin_e[..., 0],
                                   -cos_d * sin_e[..., 0] + sin_d * cos_e[..., 0]], axis=-1))
        tokens = np.concatenate(parts, axis=-1) * presence[..., None]
        embedded = _run(self.encoder, tokens)  # (batch, vehicles, size)
        size = embedded.shape[-1]
        width = size // self.heads
        query = (embedded[:, 0] @ self.query[0] + self.query[1]).reshape(batch, self.heads, 1, width)
        keys, values = np.split(embedded @ self.key_value[0] + self.key_value[1], 2, axis=-1)
        keys = keys.reshape(batch, -1, self.heads, width).transpose(0, 2, 3, 1)  # (batch, heads, width, vehicles)
        values = values.reshape(batch, -1, self.heads, width).transpose(0, 2, 1, 3)  # (batch, heads, vehicles, width)
        scores = (query @ keys) / np.sqrt(np.float32(width)) + np.where(presence, np.float32(0.0), np.float32(-np.inf))[:, None, None, :]
        scores = np.exp(scores - scores.max(axis=-1, keepdims=True))
        attended = (scores / scores.sum(axis=-1, keepdims=True)) @ values  # (batch, heads, 1, width)
        attended = attended.transpose(0, 2, 1, 3).reshape(batch, size) @ self.out[0] + self.out[1]
        return _run(self.decoder, (attended + embedded[:, 0]) / 2)


class _Flatten:
    def __call__(self, observations: np.ndarray) -> np.ndarray:
        return observations.reshape(observations.shape[0], -1)

    def refresh(self) -> None:
        pass


def _extractor(module: nn.Module):
    if isinstance(module, EgoAttentionExtractor):
        return _Attention(module)
    if isinstance(module, FlattenExtractor):
        return _Flatten()
    raise TypeError(f"NumpyActorCritic does not know the features extractor {type(module).__name__}")


class NumpyActorCritic:
    """Logits and values of an SB3 ``ActorCriticPolicy`` over a Discrete action space, in numpy."""

    def __init__(self, policy):
        self.policy = policy
        self.shared = policy.share_features_extractor
        self.pi_extractor = _extractor(policy.pi_features_extractor)
        self.vf_extractor = self.pi_extractor if self.shared else _extractor(policy.vf_features_extractor)
        self.refresh()

    def refresh(self) -> None:
        """Copy the policy's current weights (after each update)."""
        policy = self.policy
        for extractor in [self.pi_extractor] if self.shared else [self.pi_extractor, self.vf_extractor]:
            extractor.refresh()
        self.pi_layers = _layers(policy.mlp_extractor.policy_net) + _layers(policy.action_net)
        self.vf_layers = _layers(policy.mlp_extractor.value_net) + _layers(policy.value_net)

    def logits_and_values(self, observations: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(batch, actions) logits and (batch,) values of float32 observations (batch, size)."""
        observations = np.asarray(observations, dtype=np.float32)
        pi_features = self.pi_extractor(observations)
        vf_features = pi_features if self.shared else self.vf_extractor(observations)
        return _run(self.pi_layers, pi_features), _run(self.vf_layers, vf_features)[:, 0]
