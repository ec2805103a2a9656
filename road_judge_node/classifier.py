"""The ViT responsibility classifier: one bird's-eye collision frame in, the ego's liability class out.

A deployed car has images, not simulator state, so this model (trained on frames labelled by the
KG rules, see ``road_judge_node.train``) is the live judge. The judge node calls::

    classifier = LiabilityClassifier.load("ros_ws/models/judge_intersection.pt")
    liability_class, probabilities = classifier.predict(frame_rgb)   # 256x256x3 uint8

Checkpoint format (``torch.load(path, weights_only=True)`` safe: tensors and plain types only)::

    {"format": "road-judge-vit/1", "state_dict": {...}, "metadata": {...}}

``metadata`` holds the scenario, classes, the input spec (frame the model expects and how it is
cropped and scaled), the timm model spec, the dataset hash, metrics and how the file was made, and
``fact_heads``: the network's outputs are the 3 liability logits followed by one group of logits per
fact head (a rule fact such as ``other.in_roundabout`` and its values). The fact heads are trained as
auxiliary tasks, dense supervision on exactly the cues the rules read; :meth:`LiabilityClassifier.facts`
reads them (what the ViT believes it sees), and the liability class never depends on them.
Preprocessing lives here only (:func:`preprocess`), so training, evaluation and the live judge
feed the network identically.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

CLASSES = ("primary", "shared", "secondary")
RATIO = {"primary": 1.0, "shared": 0.5, "secondary": 0.0}
CHECKPOINT_FORMAT = "road-judge-vit/1"
TIMM_NAME = "vit_tiny_patch16_224"


class ModelFileError(RuntimeError):
    """A model file that is missing, unreadable or not a ROAD judge checkpoint; the message names it."""


def default_input_spec() -> dict:
    """How a BEV frame becomes the network's input (units in comments)."""
    return {
        "frame_size": 256,  # [px] side of the rgb8 BEV frame the sim node publishes
        "view_m": 64.0,  # [m] side of the area the frame shows
        "frame_history": 3,  # policy steps of motion trails drawn in the frame
        "crop_px": 96,  # [px] centre crop kept (the collision is at the ego, the frame's centre): 24 m
        "input_px": 64,  # [px] side the crop is resized to (2.67 px per metre)
        "mean": 0.5,  # pixel normalisation after scaling to [0, 1]
        "std": 0.5,
    }


def default_model_spec(input_px: int = 64) -> dict:
    """timm keyword overrides of ``vit_tiny_patch16_224`` (a small ViT trained from scratch).

    A three-layer convolution stem (8x downsampling) feeds 64 tokens of 3 m x 3 m to four transformer
    blocks: a CPU step costs what a plain 6-px patch ViT on 48 px costs, but the stem resolves the
    details the rules depend on (whose front touches whose rear). Average pooling of the tokens
    instead of a class token learns faster from a few thousand frames. ``num_classes`` is set from
    the fact heads at training time.
    """
    return {"img_size": input_px, "patch_size": 1, "conv_stem": [16, 32, 64], "embed_dim": 96, "depth": 4,
            "num_heads": 3, "class_token": False, "global_pool": "avg", "num_classes": len(CLASSES)}


def fact_value(facts: dict, path: str):
    """``facts['ego']['turn']`` for ``ego.turn``; None when absent."""
    party, _, name = path.partition(".")
    return (facts.get(party) or {}).get(name)


def build_model(model_spec: dict):
    """The timm registry model with ROAD's overrides; never pretrained (no weight downloads).

    ``conv_stem`` (optional, a list of channel widths) replaces the linear patch projection with
    timm's ``HybridEmbed`` over a small stride-2 convolution stack, as timm's hybrid ViTs do: early
    convolutions make a ViT trained from scratch on a few thousand frames far more sample-efficient
    (the transformer then works on tokens of 2**len(conv_stem) * patch_size pixels).
    """
    import functools

    import timm
    from timm.layers import HybridEmbed

    spec = dict(model_spec)
    stem_widths = spec.pop("conv_stem", None)
    if stem_widths:
        spec["embed_layer"] = functools.partial(HybridEmbed, backbone=conv_stem(stem_widths))
    return timm.create_model(TIMM_NAME, pretrained=False, **spec)


def conv_stem(widths):
    """3x3 convolutions, stride 2 each, with batch norm and ReLU: 2**len(widths) downsampling."""
    from torch import nn

    layers, channels = [], 3
    for width in widths:
        layers += [nn.Conv2d(channels, int(width), 3, stride=2, padding=1, bias=False), nn.BatchNorm2d(int(width)),
                   nn.ReLU(inplace=True)]
        channels = int(width)
    return nn.Sequential(*layers)


def preprocess(frames: np.ndarray, input_spec: dict) -> np.ndarray:
    """uint8 frames (N x S x S x 3 or S x S x 3, rgb) -> float32 N x 3 x P x P network input."""
    import cv2

    frames = np.asarray(frames)
    if frames.ndim == 3:
        frames = frames[None]
    size, crop, side = input_spec["frame_size"], input_spec["crop_px"], input_spec["input_px"]
    check_frame_shape(frames[0], input_spec)
    start = (size - crop) // 2
    out = np.empty((len(frames), 3, side, side), np.float32)
    for k, frame in enumerate(frames):
        patch = frame[start:start + crop, start:start + crop]
        if crop != side:
            patch = cv2.resize(patch, (side, side), interpolation=cv2.INTER_AREA)
        out[k] = patch.transpose(2, 0, 1)
    out *= 1.0 / 255.0
    out -= input_spec["mean"]
    out *= 1.0 / input_spec["std"]
    return out


def trained_quarter_turns(metadata: dict) -> tuple:
    """The rotations a model saw in training: its scenario's label-preserving quarter turns when it
    was trained with rotation augmentation (``train_config.rotate``), else none."""
    if not metadata.get("train_config", {}).get("rotate"):
        return (0,)
    from road_sim_node.session import LABEL_PRESERVING_QUARTER_TURNS

    return tuple(LABEL_PRESERVING_QUARTER_TURNS[metadata["scenario"]])


def output_widths(metadata: dict) -> list[int]:
    """Logits per output group: the liability classes, then each fact head's values."""
    return [len(CLASSES)] + [len(head["values"]) for head in metadata.get("fact_heads", [])]


def split_outputs(outputs, metadata: dict, fact_heads: bool = True) -> list:
    """The network's N x outputs as its groups [liability N x 3, fact head 1, ...] (the liability
    group alone with ``fact_heads=False``); works on torch tensors and numpy arrays."""
    widths = output_widths(metadata) if fact_heads else [len(CLASSES)]
    groups, begin = [], 0
    for width in widths:
        groups.append(outputs[:, begin:begin + width])
        begin += width
    return groups


def check_frame_shape(frame: np.ndarray, input_spec: dict) -> None:
    size = input_spec["frame_size"]
    if frame.shape != (size, size, 3) or frame.dtype != np.uint8:
        raise ValueError(f"frame is {frame.dtype} {tuple(frame.shape)}; the model expects uint8 ({size}, {size}, 3) rgb")


def read_checkpoint(path, device: str = "cpu") -> dict:
    """The checkpoint document, with every failure turned into a ModelFileError naming the file."""
    import torch

    path = Path(path)
    if not path.is_file():
        raise ModelFileError(f"model file {path} does not exist (train one with `road judge train`, or use the "
                             "shipped ros_ws/models/judge_<scenario>.pt)")
    try:
        document = torch.load(path, map_location=device, weights_only=True)
    except Exception as exc:  # torch raises several types for truncated / foreign files
        raise ModelFileError(f"model file {path} is not a readable torch checkpoint (weights_only=True): "
                             f"{type(exc).__name__}: {_reason(exc)}") from exc
    if not isinstance(document, dict) or document.get("format") != CHECKPOINT_FORMAT:
        found = document.get("format") if isinstance(document, dict) else type(document).__name__
        raise ModelFileError(f"model file {path}: format {found!r}, expected {CHECKPOINT_FORMAT!r}")
    for key in ("state_dict", "metadata"):
        if not isinstance(document.get(key), dict):
            raise ModelFileError(f"model file {path}: field {key!r} is missing or not a mapping")
    for key in ("classes", "input", "model"):
        if key not in document["metadata"]:
            raise ModelFileError(f"model file {path}: metadata field {key!r} is missing")
    if tuple(document["metadata"]["classes"]) != CLASSES:
        raise ModelFileError(f"model file {path}: classes {document['metadata']['classes']!r}, expected {CLASSES}")
    outputs = sum(output_widths(document["metadata"]))
    if document["metadata"]["model"].get("num_classes") != outputs:
        raise ModelFileError(f"model file {path}: metadata field 'model.num_classes' is "
                             f"{document['metadata']['model'].get('num_classes')!r} but the classes and fact heads "
                             f"need {outputs} outputs")
    return document


def _reason(exc: Exception) -> str:
    """The informative line of a torch.load error (its first lines are generic advice)."""
    lines = [line.strip() for line in str(exc).splitlines() if line.strip()]
    for line in lines:
        if line.startswith("WeightsUnpickler error"):
            return line[:300]
    return lines[0][:300] if lines else "no detail"


class LiabilityClassifier:
    """A loaded judge ViT in eval mode; ``predict`` is one frame in, (class, probabilities) out."""

    def __init__(self, model, metadata: dict, device: str = "cpu", path: str | None = None,
                 test_time_turns: bool = False):
        self.model = model
        self.metadata = metadata
        self.device = device
        self.path = path
        self.input_spec = metadata["input"]
        self.turns = trained_quarter_turns(metadata) if test_time_turns else (0,)

    @classmethod
    def load(cls, path, device: str = "cpu", threads: int | None = 1,
             test_time_turns: bool = False) -> "LiabilityClassifier":
        """Load a checkpoint; ``threads`` sets torch's intra-op threads (None: leave as is).

        One thread is the default because a single small frame gains nothing from more, and the
        judge shares the CPU with the simulator and the learner: fewer threads, steadier latency.
        ``test_time_turns``: average the outputs over the label-preserving quarter turns the model
        was trained with (:func:`trained_quarter_turns`; 2 or 4 network passes per frame, batched).
        """
        import torch

        if threads is not None:
            torch.set_num_threads(int(threads))
        document = read_checkpoint(path, device)
        metadata = document["metadata"]
        try:
            model = build_model(metadata["model"])
            model.load_state_dict({k: v.float() for k, v in document["state_dict"].items()})
        except (RuntimeError, TypeError, KeyError) as exc:
            raise ModelFileError(f"model file {path}: weights do not fit its model spec {metadata['model']}: "
                                 f"{str(exc).splitlines()[0]}") from exc
        model.to(device).eval()
        classifier = cls(model, metadata, device, str(path), test_time_turns)
        classifier._warm_up()
        return classifier

    def _warm_up(self) -> None:
        # The first calls pay for lazy allocations; do that at load time, not on the first collision.
        size = self.input_spec["frame_size"]
        blank = np.zeros((size, size, 3), np.uint8)
        for _ in range(2):
            self.predict(blank)

    def probabilities(self, frames: np.ndarray) -> np.ndarray:
        """N x 3 class probabilities for uint8 frames N x S x S x 3 (batched; evaluation uses it)."""
        return self.output_groups(frames, fact_heads=False)[0]

    def facts(self, frame_rgb: np.ndarray) -> dict:
        """The fact heads' reading of one frame: {fact: (value, probability)}; {} for a model without heads."""
        frame = np.asarray(frame_rgb)
        check_frame_shape(frame, self.input_spec)
        groups = self.output_groups(frame[None])[1:]
        return {head["fact"]: (head["values"][int(p[0].argmax())], float(p[0].max()))
                for head, p in zip(self.metadata.get("fact_heads", []), groups)}

    def output_groups(self, frames: np.ndarray, fact_heads: bool = True) -> list[np.ndarray]:
        """Softmax of each output group for uint8 frames N x S x S x 3: [liability N x 3, fact head 1, ...]
        (only the liability group with ``fact_heads=False``: the live judge's path, ~1 ms cheaper)."""
        import torch

        batch = torch.from_numpy(preprocess(frames, self.input_spec)).to(self.device)
        if len(self.turns) > 1:  # one batch of every turn of every frame; outputs averaged per frame below
            batch = torch.cat([torch.rot90(batch, turn, dims=(2, 3)) for turn in self.turns])
        with torch.inference_mode():
            logits = self.model(batch).float()
            return [torch.softmax(group, dim=1).reshape(len(self.turns), -1, group.shape[1]).mean(dim=0).cpu().numpy()
                    for group in split_outputs(logits, self.metadata, fact_heads)]

    def predict(self, frame_rgb: np.ndarray) -> tuple[str, dict[str, float]]:
        """Liability class and class probabilities of one rgb8 frame; ValueError on a wrong shape or dtype."""
        frame = np.asarray(frame_rgb)
        check_frame_shape(frame, self.input_spec)
        probabilities = self.probabilities(frame[None])[0]
        best = int(np.argmax(probabilities))
        return CLASSES[best], {name: float(p) for name, p in zip(CLASSES, probabilities)}
