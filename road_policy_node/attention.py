"""Ego-attention over the Kinematics table (Leurent & Mercat 2019, "Social Attention for
Autonomous Decision-Making in Dense Traffic"), as an SB3 features extractor.

Why attention: the right-of-way is a relation between the ego and *one* other vehicle (the one
coming from the right, the one already circulating). A flat MLP over 15 x 7 numbers has to learn
that relation once per row slot, and the slot a vehicle lands in changes with distance order; an
attention layer scores every vehicle with the same weights and lets the ego's query pick the one
that matters, whatever its slot. Empty rows (presence 0) are masked out, so the number of
vehicles does not change what the ego sees.

What each vehicle's token holds (all from the simulator's normalised Kinematics rows, so the
message on ``road/observation`` stays highway-env's table):

- presence, absolute position and velocity, heading as cos/sin: where on the map it is, which
  arm it is on and where it is going (priority at the intersection is a property of the road);
- position and velocity relative to the ego, rotated into the ego's heading frame: ahead/behind,
  left/right and closing speed read the same on every arm;
- any further columns of the table as they are, and when it has highway-env's destination
  direction (cos_d, sin_d: the ego's route, the others' turn signals) that direction in the ego's
  frame too. Today's observation has none (``road_sim_node.envs.KINEMATICS_OBSERVATION``).

The ego's own token is the query; keys and values come from every present vehicle, the ego
included (an empty junction then attends to the ego itself). The attended vector and the ego's
embedding are averaged, as in the paper, and decoded into the features the policy and value heads
share.
"""

from __future__ import annotations

import gymnasium as gym
import torch
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor
from torch import nn

from msgs_json.vocabulary import DESTINATION_FEATURES

POLICY_NETS = ("attention", "mlp")
REQUIRED_FEATURES = ("presence", "x", "y", "vx", "vy", "cos_h", "sin_h")
"""The Kinematics columns the extractor reads (road_sim_node.envs.KINEMATICS_OBSERVATION)."""
TOKEN_SIZE = 11
"""presence, x, y, vx, vy, cos_h, sin_h, and ego-frame dx, dy, dvx, dvy (the required features)."""
# DESTINATION_FEATURES (msgs_json.vocabulary): when the table has both, the token also holds that
# direction in the ego's heading frame (towards the ego's front / left).


def token_size(features: list[str]) -> int:
    """Length of a vehicle's token for a table with these columns: the required features and their
    ego-frame differences, every further column as it is, and the ego-frame destination direction."""
    extra = [name for name in features if name not in REQUIRED_FEATURES]
    return TOKEN_SIZE + len(extra) + (2 if set(DESTINATION_FEATURES) <= set(features) else 0)


def vehicle_tokens(table: torch.Tensor, features: list[str]) -> tuple[torch.Tensor, torch.Tensor]:
    """Tokens (batch, vehicles, TOKEN_SIZE) and presence mask (batch, vehicles) of a Kinematics table.

    Row 0 is the ego (highway-env's convention). Positions and velocities share one scale per pair
    (x/y, vx/vy) in the simulator's normalisation, so rotating the normalised differences is the
    same as rotating metres and normalising afterwards. Written as a few whole-table operations
    (a policy step runs it at batch 1, where each tensor operation costs more than its arithmetic).
    """
    extra = [name for name in features if name not in REQUIRED_FEATURES]
    order = [features.index(name) for name in (*REQUIRED_FEATURES, *extra)]
    base = table if order == list(range(table.shape[-1])) else table[..., order]
    ego = base[:, :1]
    relative = base[..., 1:5] - ego[..., 1:5]  # dx, dy, dvx, dvy
    along, across = relative[..., 0::2], relative[..., 1::2]  # (dx, dvx), (dy, dvy)
    cos_e, sin_e = ego[..., 5:6], ego[..., 6:7]
    forward, left = along * cos_e + across * sin_e, -along * sin_e + across * cos_e
    ego_frame = torch.stack([forward, left], dim=-1).flatten(-2)  # forward, left, closing forward, closing left
    presence = torch.cat([torch.ones_like(base[:, :1, 0], dtype=torch.bool), base[:, 1:, 0] > 0.5], dim=1)
    parts = [base, ego_frame]
    if set(DESTINATION_FEATURES) <= set(extra):
        cos_d = base[..., len(REQUIRED_FEATURES) + extra.index("cos_d")]
        sin_d = base[..., len(REQUIRED_FEATURES) + extra.index("sin_d")]
        parts.append(torch.stack([cos_d * cos_e[..., 0] + sin_d * sin_e[..., 0],
                                  -cos_d * sin_e[..., 0] + sin_d * cos_e[..., 0]], dim=-1))
    tokens = torch.cat(parts, dim=-1)
    return tokens * presence.unsqueeze(-1), presence


class EgoAttentionExtractor(BaseFeaturesExtractor):
    """Flat Kinematics vector -> ``features_dim`` features through one ego-attention layer."""

    def __init__(self, observation_space: gym.spaces.Box, vehicles: int, features: list[str],
                 embed_dim: int = 64, heads: int = 2, features_dim: int = 64):
        missing = [name for name in REQUIRED_FEATURES if name not in features]
        if missing:
            raise ValueError(f"the ego-attention policy needs Kinematics features {missing}; the observation has {features}")
        size = int(observation_space.shape[0])
        if size != vehicles * len(features):
            raise ValueError(f"observation of {size} values is not {vehicles} vehicles x {len(features)} features")
        if embed_dim % heads:
            raise ValueError(f"embed_dim {embed_dim} is not divisible by heads {heads}")
        super().__init__(observation_space, features_dim)
        self.vehicles, self.features = int(vehicles), list(features)
        self.encoder = nn.Sequential(nn.Linear(token_size(self.features), embed_dim), nn.ReLU(), nn.Linear(embed_dim, embed_dim), nn.ReLU())
        self.attention = nn.MultiheadAttention(embed_dim, heads, batch_first=True)
        self.decoder = nn.Sequential(nn.Linear(embed_dim, features_dim), nn.ReLU())

    def forward(self, observations: torch.Tensor) -> torch.Tensor:
        table = observations.reshape(observations.shape[0], self.vehicles, len(self.features))
        tokens, presence = vehicle_tokens(table, self.features)
        embedded = self.encoder(tokens)
        ego = embedded[:, :1]
        return self.decoder(((self._ego_attention(ego, embedded, presence) + ego) / 2).squeeze(1))

    def _ego_attention(self, ego: torch.Tensor, embedded: torch.Tensor, presence: torch.Tensor) -> torch.Tensor:
        """``self.attention(ego, embedded, embedded, key_padding_mask=~presence)`` for the one query:
        the same parameters and arithmetic as ``nn.MultiheadAttention`` (scaled dot products,
        masked softmax, the output projection), in a handful of operations instead of its general
        path, which at batch 1 costs more than the network."""
        attention = self.attention
        batch, vehicles, size = embedded.shape
        heads = attention.num_heads
        width = size // heads
        weight, bias = attention.in_proj_weight, attention.in_proj_bias
        query = nn.functional.linear(ego, weight[:size], bias[:size]).view(batch, heads, 1, width)
        keys, values = nn.functional.linear(embedded, weight[size:], bias[size:]).split(size, dim=-1)
        keys = keys.view(batch, vehicles, heads, width).transpose(1, 2)
        values = values.view(batch, vehicles, heads, width).transpose(1, 2)
        mask = torch.zeros(presence.shape, dtype=query.dtype).masked_fill(~presence, float("-inf"))
        attended = nn.functional.scaled_dot_product_attention(query, keys, values, attn_mask=mask[:, None, None, :])
        return attention.out_proj(attended.transpose(1, 2).reshape(batch, 1, size))

    def attention_weights(self, observations: torch.Tensor) -> torch.Tensor:
        """(batch, vehicles) attention of the ego on each row, averaged over heads: for figures."""
        table = observations.reshape(observations.shape[0], self.vehicles, len(self.features))
        tokens, presence = vehicle_tokens(table, self.features)
        embedded = self.encoder(tokens)
        _, weights = self.attention(embedded[:, :1], embedded, embedded, key_padding_mask=~presence,
                                    need_weights=True, average_attn_weights=True)
        return weights.squeeze(1)


def policy_kwargs(policy_net: str, net_arch: list, vehicles: int, features: list[str],
                  share_extractor: bool = True) -> dict:
    """``policy_kwargs`` of SB3's ActorCriticPolicy for ``policy_net`` (attention | mlp).

    ``share_extractor``: one attention extractor for the policy and the value head (SB3's default),
    or one each, so the value loss (returns of tens) cannot reshape the features the policy reads.
    Plain types only besides the class, so the same dict rebuilds a saved policy (policy_io).
    """
    if policy_net not in POLICY_NETS:
        raise ValueError(f"policy_net must be one of {POLICY_NETS}, got {policy_net!r}")
    # Adam's fused kernel: one pass over all parameters instead of a few small tensor operations per
    # parameter tensor (32 of them with two extractors); PPO's update ran about 10 % faster with it.
    kwargs = {"net_arch": dict(net_arch) if isinstance(net_arch, dict) else list(net_arch),
              "optimizer_kwargs": {"fused": True}}
    if policy_net == "attention":
        kwargs.update(features_extractor_class=EgoAttentionExtractor,
                      features_extractor_kwargs={"vehicles": int(vehicles), "features": list(features)},
                      share_features_extractor=bool(share_extractor))
    return kwargs
