"""``road judge train``: the ViT responsibility classifier, trained from scratch on a collision dataset.

As in the paper: a Vision Transformer on the labelled bird's-eye collision frames with Gaussian-noise
augmentation. The rare shared class gets class-weighted loss (or a class-balanced sampler). Every
epoch writes TensorBoard scalars, a resumable checkpoint (model, optimiser, schedule, history, RNG
state) and the accuracy/loss curves PNG (the paper's Fig. 6); the model file itself (``--out``) is
the epoch with the best validation weighted F1, written atomically with its metadata, plus a
``<out>.manifest.json`` (command, sha256, dataset hash, metrics).

Kill it and run the same command again: it continues from the last finished epoch.
"""

from __future__ import annotations

import json
import platform
import subprocess
import sys
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from msgs_json.vocabulary import LIABILITY_CLASSES, LIABILITY_RATIO
from road_judge_node import classifier as clf
from road_judge_node.dataset import DatasetError, command_line, dataset_hash, load_manifest, load_samples
from road_runtime import atomic

REPO = Path(__file__).resolve().parents[1]


@dataclass
class ClassifierTrainConfig:
    """Training hyper-parameters (one place; stored in the checkpoint and checked on resume)."""

    epochs: int = 40
    """Passes over the training split."""
    batch_size: int = 32
    """Frames per optimiser step."""
    lr: float = 1e-3
    """Peak AdamW learning rate (after warm-up; cosine decay to lr/50)."""
    warmup_epochs: int = 3
    """Linear warm-up from lr/10 (ViTs from scratch are unstable at full lr on step 0)."""
    weight_decay: float = 0.05
    """AdamW decoupled weight decay."""
    noise_std: float = 0.1
    """Gaussian-noise augmentation: std in normalised input units (pixels are in [-1, 1])."""
    noise_prob: float = 0.5
    """Fraction of training frames that get noise."""
    shift_px: int = 2
    """Random translation of up to this many input pixels (the ego is never exactly centred in pixels)."""
    rotate: bool = True
    """Rotate each training frame by a random one of the scenario's label-preserving quarter turns
    (road_sim_node.frame_style.LABEL_PRESERVING_QUARTER_TURNS): 4x the roundabout data, 2x the intersection's."""
    balance: str = "weights"
    """Rare-class remedy: weights (inverse-frequency loss weights) | sampler (class-balanced) | none."""
    label_smoothing: float = 0.05
    """Cross-entropy label smoothing."""
    seed: int = 0
    """Initialisation, batch order and augmentation."""
    input: dict = field(default_factory=clf.default_input_spec)
    """Frame -> input transform (classifier.default_input_spec)."""
    model: dict | None = None
    """timm overrides (classifier.default_model_spec); None: the default for input['input_px']."""
    fact_heads: list = field(default_factory=lambda: list(DEFAULT_FACT_HEADS))
    """Rule facts the network also learns to read from the frame (auxiliary heads; see classifier)."""
    fact_weight: float = 0.5
    """Weight of the mean fact-head loss next to the liability loss (0: no fact heads)."""

    def resolved_model(self) -> dict:
        return dict(self.model) if self.model else clf.default_model_spec(self.input["input_px"])


DEFAULT_FACT_HEADS = (
    "collision.impact_type", "collision.approach_relation", "collision.same_stream",
    "ego.region", "other.region", "ego.turn", "other.turn", "ego.on_priority_road", "other.on_priority_road",
    "ego.entering_roundabout", "other.entering_roundabout", "ego.in_roundabout", "other.in_roundabout",
    "ego.is_rear_party", "other.is_rear_party", "ego.lane_changing", "other.lane_changing",
    "ego.changing_into_other_lane", "other.changing_into_other_lane", "ego.ran_into_standing_vehicle",
    "other.ran_into_standing_vehicle", "ego.standing", "other.standing",
    "ego.impact_side", "other.impact_side", "ego.reversing", "other.reversing",
)
"""The facts the deciding standards read (kg/data/standards.yaml) that a frame can show: where each
party is, how it moves and how they met. None depends on the compass direction, so the rotation
augmentation keeps them true; facts a frame cannot show (indicators, over-speed by a few km/h) are left out."""


def fact_heads_of(samples: list[dict], facts: list[str]) -> list[dict]:
    """One head per fact with at least two values among the training samples, values sorted by text."""
    heads = []
    for fact in facts:
        values = {clf.fact_value(s["verdict"].get("facts", {}), fact) for s in samples} - {None}
        if len(values) >= 2:
            heads.append({"fact": fact, "values": sorted(values, key=str)})
    return heads


def fact_targets(samples: list[dict], heads: list[dict]) -> np.ndarray:
    """N x heads value indices; -1 where a sample lacks the fact or has a value the head does not know."""
    out = np.full((len(samples), len(heads)), -1, dtype=np.int64)
    for k, sample in enumerate(samples):
        facts = sample["verdict"].get("facts", {})
        for h, head in enumerate(heads):
            value = clf.fact_value(facts, head["fact"])
            if value in head["values"]:
                out[k, h] = head["values"].index(value)
    return out


def load_frames(samples: list[dict], input_spec: dict, progress: bool = True) -> np.ndarray:
    """Decoded and cropped/resized frames, N x 3 x P x P float32 (the network's input, unaugmented)."""
    import cv2
    from tqdm import tqdm

    side = input_spec["input_px"]
    out = np.empty((len(samples), 3, side, side), np.float32)
    for k, sample in enumerate(tqdm(samples, desc="frames", unit="frame", disable=not progress, leave=False)):
        image = cv2.imread(sample["image_path"], cv2.IMREAD_COLOR)
        if image is None:
            raise DatasetError(f"{sample['image_path']}: missing or unreadable image (episode {sample['episode']})")
        out[k] = clf.preprocess(cv2.cvtColor(image, cv2.COLOR_BGR2RGB), input_spec)[0]
    return out


def labels_of(samples: list[dict]) -> np.ndarray:
    return np.array([LIABILITY_CLASSES.index(s["label"]) for s in samples], dtype=np.int64)


MAX_CLASS_WEIGHT = 10.0
"""Cap of a class weight: a class of a handful of frames (the intersection's shared class) must not
dominate the loss so much that training turns unstable."""


def class_weights(labels: np.ndarray) -> np.ndarray:
    """Inverse-frequency weights (1 for a balanced set), capped at MAX_CLASS_WEIGHT; an absent class gets 1."""
    counts = np.bincount(labels, minlength=len(LIABILITY_CLASSES)).astype(float)
    weights = np.where(counts > 0, len(labels) / (len(LIABILITY_CLASSES) * np.maximum(counts, 1)), 1.0)
    return np.minimum(weights, MAX_CLASS_WEIGHT)


def metrics_of(labels: np.ndarray, predictions: np.ndarray) -> dict:
    """Accuracy, weighted precision/recall/F1 (the paper's Table 5), per-class recall, confusion matrix."""
    count = len(LIABILITY_CLASSES)
    confusion = np.zeros((count, count), dtype=int)
    for truth, guess in zip(labels, predictions):
        confusion[truth, guess] += 1
    support = confusion.sum(axis=1)
    predicted = confusion.sum(axis=0)
    true_positive = np.diag(confusion)
    precision = np.divide(true_positive, predicted, out=np.zeros(count), where=predicted > 0)
    recall = np.divide(true_positive, support, out=np.zeros(count), where=support > 0)
    f1 = np.divide(2 * precision * recall, precision + recall, out=np.zeros(count), where=(precision + recall) > 0)
    total = max(1, support.sum())
    weights = support / total
    return {
        "samples": int(support.sum()),
        "accuracy": float(true_positive.sum() / total),
        "weighted_precision": float((precision * weights).sum()),
        "weighted_recall": float((recall * weights).sum()),
        "weighted_f1": float((f1 * weights).sum()),
        "per_class": {name: {"support": int(support[k]), "precision": float(precision[k]),
                             "recall": float(recall[k]) if support[k] else None, "f1": float(f1[k])}
                      for k, name in enumerate(LIABILITY_CLASSES)},
        "confusion": confusion.tolist(),
    }


def plot_curves(history: list[dict], path: Path, title: str) -> None:
    """Train/val accuracy and loss per epoch (the paper's Fig. 6)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    epochs = [h["epoch"] for h in history]
    figure, (acc_axis, loss_axis) = plt.subplots(1, 2, figsize=(10, 3.8))
    acc_axis.plot(epochs, [h["train_accuracy"] for h in history], label="train")
    acc_axis.plot(epochs, [h["val_accuracy"] for h in history], label="val")
    acc_axis.set(xlabel="epoch", ylabel="accuracy", title="accuracy", ylim=(0, 1.01))
    loss_axis.plot(epochs, [h["train_loss"] for h in history], label="train")
    loss_axis.plot(epochs, [h["val_loss"] for h in history], label="val")
    loss_axis.set(xlabel="epoch", ylabel="cross-entropy", title="loss")
    for axis in (acc_axis, loss_axis):
        axis.grid(alpha=0.3)
        axis.legend()
    figure.suptitle(title)
    figure.tight_layout()
    atomic.write_figure(figure, path, dpi=110)
    plt.close(figure)


def git_commit() -> str | None:
    try:
        return subprocess.run(["git", "-C", str(REPO), "rev-parse", "HEAD"], capture_output=True, text=True,
                              check=True, timeout=10).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return None


class Trainer:
    def __init__(self, config: ClassifierTrainConfig, data_dir: Path, out: Path, run_dir: Path, device: str = "cpu",
                 threads: int | None = None, progress: bool = True, command: str | None = None):
        self.config, self.data_dir, self.out, self.run_dir = config, Path(data_dir), Path(out), Path(run_dir)
        self.device, self.threads, self.progress = device, threads, progress
        self.command = command or command_line()
        self.last_path = self.run_dir / "last.pt"

    # --- data ------------------------------------------------------------------------------
    def _load_data(self) -> None:
        manifest = load_manifest(self.data_dir)
        self.data_manifest = manifest
        data_config = manifest["config"]
        spec = self.config.input
        mismatch = clf.frame_mismatch(spec, data_config)
        if mismatch:
            raise DatasetError(f"{self.data_dir / 'manifest.json'}: {mismatch}")
        self.dataset_hash = manifest.get("dataset_hash") or dataset_hash(self.data_dir)
        self.train_samples = load_samples(self.data_dir, "train")
        self.val_samples = load_samples(self.data_dir, "val")
        if not self.train_samples or not self.val_samples:
            raise DatasetError(f"{self.data_dir}: needs samples in both train ({len(self.train_samples)}) "
                               f"and val ({len(self.val_samples)}) splits")
        self.train_x = load_frames(self.train_samples, spec, self.progress)
        self.val_x = load_frames(self.val_samples, spec, self.progress)
        self.train_y, self.val_y = labels_of(self.train_samples), labels_of(self.val_samples)
        self.fact_heads = fact_heads_of(self.train_samples, self.config.fact_heads) if self.config.fact_weight > 0 else []
        self.output_layout = {"fact_heads": self.fact_heads}
        """What classifier.split_outputs needs to cut the network's outputs into liability and fact groups."""
        self.train_f = fact_targets(self.train_samples, self.fact_heads)
        self.val_f = fact_targets(self.val_samples, self.fact_heads)
        self.model_spec = {**self.config.resolved_model(), "num_classes": sum(clf.output_widths(self.output_layout))}
        self.quarter_turns = clf.trained_quarter_turns({"scenario": data_config["scenario"],
                                                        "train_config": {"rotate": self.config.rotate}})

    # --- checkpoints -----------------------------------------------------------------------
    def _metadata(self, history: list[dict], best: dict | None) -> dict:
        import timm
        import torch

        manifest = self.data_manifest
        return {
            "scenario": manifest["config"]["scenario"],
            "classes": list(LIABILITY_CLASSES),
            "ratio": dict(LIABILITY_RATIO),
            "input": dict(self.config.input),
            "model": self.model_spec,
            "fact_heads": self.fact_heads,
            "timm_name": clf.TIMM_NAME,
            "dataset": {
                "hash": self.dataset_hash,
                "path": str(self.data_dir),
                "base_seed": manifest["config"]["seed"],
                "labeller": dict(manifest["labeller"]),
                "class_counts": manifest.get("class_counts"),
                "splits_used": ["train", "val"],
            },
            "metrics": {"best_epoch": best["epoch"] if best else None, "val": best["val_metrics"] if best else None,
                        "epochs_run": len(history)},
            "train_config": json.loads(json.dumps(asdict(self.config))),
            "made_by": {"command": self.command, "git_commit": git_commit(), "torch": str(torch.__version__),
                        "timm": str(timm.__version__), "python": platform.python_version(),
                        "device": self.device, "time": time.strftime("%Y-%m-%dT%H:%M:%S%z")},
        }

    def _resume_state(self, model, optimizer, scheduler):
        import torch

        if not self.last_path.exists():
            return 0, [], None
        state = torch.load(self.last_path, map_location="cpu", weights_only=True)
        stored = state["train_config"]
        now = json.loads(json.dumps(asdict(self.config)))
        for key in now:
            if key != "epochs" and stored.get(key) != now[key]:
                raise DatasetError(f"{self.last_path}: train_config.{key} is {stored.get(key)!r} but this run asks "
                                   f"for {now[key]!r}; pass the same options or --fresh")
        if state["dataset_hash"] != self.dataset_hash:
            raise DatasetError(f"{self.last_path}: trained on dataset {state['dataset_hash'][:16]}, "
                               f"{self.data_dir} is {self.dataset_hash[:16]}; pass --fresh to start over")
        model.load_state_dict(state["model"])
        optimizer.load_state_dict(state["optimizer"])
        scheduler.load_state_dict(state["scheduler"])
        torch.set_rng_state(state["torch_rng"])
        self.rng = np.random.default_rng()
        self.rng.bit_generator.state = json.loads(state["numpy_rng"])
        return int(state["epoch"]) + 1, list(state["history"]), state["best"]

    def _save_last(self, epoch, model, optimizer, scheduler, history, best) -> None:
        import torch

        atomic.torch_save({
            "epoch": epoch, "model": model.state_dict(), "optimizer": optimizer.state_dict(),
            "scheduler": scheduler.state_dict(), "history": history, "best": best,
            "train_config": json.loads(json.dumps(asdict(self.config))), "dataset_hash": self.dataset_hash,
            "torch_rng": torch.get_rng_state(), "numpy_rng": json.dumps(self.rng.bit_generator.state),
        }, self.last_path)

    def _write_model(self, best_state: dict, history: list[dict], best: dict) -> dict:
        # A JSON round trip guarantees plain types: torch.load(weights_only=True) refuses anything else.
        metadata = json.loads(json.dumps(self._metadata(history, best)))
        atomic.torch_save({"format": clf.CHECKPOINT_FORMAT, "state_dict": best_state, "metadata": metadata},
                              self.out)
        manifest = {
            "model": self.out.name,
            "sha256": atomic.sha256(self.out),
            "bytes": self.out.stat().st_size,
            "scenario": metadata["scenario"],
            "dataset_hash": self.dataset_hash,
            "labeller": metadata["dataset"]["labeller"],
            "class_counts": metadata["dataset"]["class_counts"],
            "input": metadata["input"],
            "model_spec": metadata["model"],
            "train_config": metadata["train_config"],
            "metrics": {"val": best["val_metrics"], "best_epoch": best["epoch"]},
            "made_by": metadata["made_by"],
            "evaluations": {},
        }
        manifest_path = manifest_path_of(self.out)
        if manifest_path.exists():  # keep evaluations of the same file (same sha256)
            old = json.loads(manifest_path.read_text())
            if old.get("sha256") == manifest["sha256"]:
                manifest["evaluations"] = old.get("evaluations", {})
        atomic.write_json(manifest_path, manifest)
        return manifest

    # --- loop --------------------------------------------------------------------------------
    def run(self) -> dict:
        import torch
        from torch.utils.tensorboard import SummaryWriter
        from tqdm import tqdm

        if self.threads:
            torch.set_num_threads(self.threads)
        config = self.config
        torch.manual_seed(config.seed)
        self.rng = np.random.default_rng(config.seed)
        self._load_data()
        self.run_dir.mkdir(parents=True, exist_ok=True)
        self.out.parent.mkdir(parents=True, exist_ok=True)
        model = clf.build_model(self.model_spec).to(self.device)
        optimizer = torch.optim.AdamW(model.parameters(), lr=config.lr, weight_decay=config.weight_decay)
        steps_per_epoch = int(np.ceil(len(self.train_x) / config.batch_size))
        total_steps, warmup_steps = config.epochs * steps_per_epoch, config.warmup_epochs * steps_per_epoch

        def schedule(step: int) -> float:
            if step < warmup_steps:
                return 0.1 + 0.9 * step / max(1, warmup_steps)
            progress = (step - warmup_steps) / max(1, total_steps - warmup_steps)
            return float(0.02 + 0.98 * 0.5 * (1 + np.cos(np.pi * min(1.0, progress))))  # plain float: last.pt loads weights_only

        scheduler = torch.optim.lr_scheduler.LambdaLR(optimizer, schedule)
        start_epoch, history, best = self._resume_state(model, optimizer, scheduler)
        weights = class_weights(self.train_y)
        loss_weights = torch.tensor(weights if config.balance == "weights" else np.ones(len(LIABILITY_CLASSES)),
                                    dtype=torch.float32, device=self.device)
        criterion = torch.nn.CrossEntropyLoss(weight=loss_weights, label_smoothing=config.label_smoothing)
        plain_criterion = torch.nn.CrossEntropyLoss()
        sample_p = weights[self.train_y] / weights[self.train_y].sum() if config.balance == "sampler" else None
        writer = SummaryWriter(str(self.run_dir / "tensorboard"))
        train_x = torch.from_numpy(self.train_x)
        train_y = torch.from_numpy(self.train_y)
        train_f = torch.from_numpy(self.train_f)
        fact_loss = FactLoss(self.output_layout, config.fact_weight)
        best_state = None
        if best is not None and (self.run_dir / "best_state.pt").exists():
            best_state = torch.load(self.run_dir / "best_state.pt", map_location="cpu", weights_only=True)
        epochs = tqdm(range(start_epoch, config.epochs), initial=start_epoch, total=config.epochs, unit="epoch",
                      desc=f"train {self.out.name}", disable=not self.progress, dynamic_ncols=True)
        for epoch in epochs:
            model.train()
            if sample_p is None:
                order = self.rng.permutation(len(train_x))
            else:
                order = self.rng.choice(len(train_x), size=len(train_x), replace=True, p=sample_p)
            loss_sum, correct, seen = 0.0, 0, 0
            for begin in range(0, len(order), config.batch_size):
                index = torch.from_numpy(order[begin:begin + config.batch_size])
                batch, target = self._augment(train_x[index]).to(self.device), train_y[index].to(self.device)
                outputs = model(batch)
                logits = clf.split_outputs(outputs, self.output_layout, fact_heads=False)[0]
                loss = criterion(logits, target) + fact_loss(outputs, train_f[index].to(self.device))
                optimizer.zero_grad(set_to_none=True)
                loss.backward()
                torch.nn.utils.clip_grad_norm_(model.parameters(), 1.0)
                optimizer.step()
                scheduler.step()
                loss_sum += float(plain_criterion(logits.detach(), target)) * len(index)
                correct += int((logits.argmax(1) == target).sum())
                seen += len(index)
            val_loss, val_predictions, val_fact_accuracy = self._evaluate(model, plain_criterion)
            val_metrics = metrics_of(self.val_y, val_predictions)
            val_metrics["fact_accuracy"] = val_fact_accuracy
            record = {"epoch": epoch, "train_loss": loss_sum / seen, "train_accuracy": correct / seen,
                      "val_loss": val_loss, "val_accuracy": val_metrics["accuracy"],
                      "val_weighted_f1": val_metrics["weighted_f1"],
                      "val_shared_recall": val_metrics["per_class"]["shared"]["recall"],
                      "val_fact_accuracy": (float(np.mean(list(val_fact_accuracy.values())))
                                            if val_fact_accuracy else None),
                      "lr": float(optimizer.param_groups[0]["lr"])}
            history.append(record)
            for key, value in record.items():
                if key != "epoch" and value is not None:
                    writer.add_scalar(key.replace("_", "/", 1), value, epoch)
            writer.flush()
            score = (val_metrics["weighted_f1"], val_metrics["accuracy"])
            if best is None or score > (best["val_metrics"]["weighted_f1"], best["val_metrics"]["accuracy"]):
                best = {"epoch": epoch, "val_metrics": val_metrics}
                best_state = {k: v.detach().cpu().clone() for k, v in model.state_dict().items()}
                atomic.torch_save(best_state, self.run_dir / "best_state.pt")
            self._save_last(epoch, model, optimizer, scheduler, history, best)
            plot_curves(history, curves_path_of(self.out), f"{self.out.stem}: {self.data_manifest['config']['scenario']}")
            epochs.set_postfix(train_acc=f"{record['train_accuracy']:.3f}", val_acc=f"{record['val_accuracy']:.3f}",
                               val_f1=f"{record['val_weighted_f1']:.3f}", refresh=False)
        writer.close()
        if best_state is None:
            raise DatasetError(f"{self.last_path}: no epoch finished (epochs={config.epochs})")
        manifest = self._write_model(best_state, history, best)
        return {"manifest": manifest, "history": history, "best": best}

    def _augment(self, batch):
        """Gaussian noise (the paper's augmentation), a label-preserving rotation and a small random
        shift, per frame."""
        import torch

        config = self.config
        batch = batch.clone()
        if len(self.quarter_turns) > 1:
            turns = self.rng.choice(self.quarter_turns, size=len(batch))
            for k, turn in enumerate(turns):
                if turn:
                    batch[k] = torch.rot90(batch[k], int(turn), dims=(1, 2))
        if config.shift_px > 0:
            shifts = self.rng.integers(-config.shift_px, config.shift_px + 1, size=(len(batch), 2))
            for k, (dy, dx) in enumerate(shifts):
                if dy or dx:
                    batch[k] = torch.roll(batch[k], shifts=(int(dy), int(dx)), dims=(1, 2))
        if config.noise_std > 0:
            noisy = torch.from_numpy(self.rng.uniform(size=len(batch)) < config.noise_prob)
            noise = torch.randn_like(batch) * config.noise_std
            batch[noisy] += noise[noisy]
        return batch

    def _evaluate(self, model, criterion) -> tuple[float, np.ndarray, dict]:
        """Val loss and predictions of the liability head, and each fact head's val accuracy."""
        import torch

        model.eval()
        predictions, fact_predictions, loss_sum = [], [], 0.0
        with torch.inference_mode():
            for begin in range(0, len(self.val_x), 256):
                batch = torch.from_numpy(self.val_x[begin:begin + 256]).to(self.device)
                target = torch.from_numpy(self.val_y[begin:begin + 256]).to(self.device)
                outputs = model(batch)
                groups = clf.split_outputs(outputs, self.output_layout)
                logits = groups[0]
                loss_sum += float(criterion(logits, target)) * len(batch)
                predictions.append(logits.argmax(1).cpu().numpy())
                fact_predictions.append(np.stack([group.argmax(1).cpu().numpy() for group in groups[1:]], axis=1)
                                        if self.fact_heads else np.zeros((len(batch), 0), np.int64))
        facts = np.concatenate(fact_predictions)
        accuracy = {}
        for h, head in enumerate(self.fact_heads):
            known = self.val_f[:, h] >= 0
            if known.any():
                accuracy[head["fact"]] = float((facts[known, h] == self.val_f[known, h]).mean())
        return loss_sum / len(self.val_x), np.concatenate(predictions), accuracy


class FactLoss:
    """Weighted mean cross-entropy of the fact heads (targets -1 are ignored)."""

    def __init__(self, output_layout: dict, weight: float):
        self.output_layout, self.weight = output_layout, weight

    def __call__(self, outputs, targets):
        import torch

        if not self.output_layout["fact_heads"] or self.weight <= 0:
            return outputs.new_zeros(())
        losses = [torch.nn.functional.cross_entropy(group, targets[:, h], ignore_index=-1)
                  for h, group in enumerate(clf.split_outputs(outputs, self.output_layout)[1:])
                  if bool((targets[:, h] >= 0).any())]
        return self.weight * torch.stack(losses).mean() if losses else outputs.new_zeros(())


def manifest_path_of(model_path: Path) -> Path:
    model_path = Path(model_path)
    return model_path.with_name(model_path.stem + ".manifest.json")


def curves_path_of(model_path: Path) -> Path:
    model_path = Path(model_path)
    return model_path.with_name(model_path.stem + ".curves.png")


def default_run_dir(model_path: Path) -> Path:
    """Resumable state and TensorBoard logs: under data/runs/ (git-ignored), not beside the model."""
    return REPO / "data" / "runs" / Path(model_path).stem


def cmd_train(args) -> int:
    import shutil

    config = ClassifierTrainConfig(epochs=args.epochs, batch_size=args.batch_size, lr=args.lr, noise_std=args.noise_std,
                         balance=args.balance, seed=args.seed, rotate=not args.no_rotate,
                         fact_weight=args.fact_weight)
    config.input.update({"crop_px": args.crop_px, "input_px": args.input_px})
    model_spec = clf.default_model_spec(args.input_px)
    model_spec.update({k: v for k, v in (("patch_size", args.patch_size), ("depth", args.depth),
                                         ("embed_dim", args.embed_dim), ("num_heads", args.num_heads)) if v})
    if args.conv_stem == "none":
        model_spec.pop("conv_stem", None)
    elif args.conv_stem:
        model_spec["conv_stem"] = [int(width) for width in args.conv_stem.split(",")]
    config.model = model_spec
    run_dir = Path(args.run_dir) if args.run_dir else default_run_dir(Path(args.out))
    if args.fresh and run_dir.exists():
        shutil.rmtree(run_dir)
    if args.device == "cuda":
        import torch

        if not torch.cuda.is_available():
            print("road judge train: --device cuda but torch sees no CUDA device", file=sys.stderr)
            return 2
    try:
        result = Trainer(config, Path(args.data), Path(args.out), run_dir, args.device, args.threads,
                         progress=not args.quiet).run()
    except DatasetError as exc:
        print(f"road judge train: {exc}", file=sys.stderr)
        return 2
    best = result["best"]
    val = best["val_metrics"]
    print(f"{args.out}: best epoch {best['epoch']}: val accuracy {val['accuracy']:.4f}, weighted F1 "
          f"{val['weighted_f1']:.4f}, shared recall {val['per_class']['shared']['recall']}; "
          f"{result['manifest']['bytes'] / 1e6:.2f} MB; curves {curves_path_of(Path(args.out))}; "
          f"TensorBoard logs {run_dir / 'tensorboard'}")
    return 0


def register(verbs) -> None:
    """Adds ``train`` to the ``judge`` group."""
    spec, model = clf.default_input_spec(), clf.default_model_spec()
    train = verbs.add_parser(
        "train", help="train the ViT responsibility classifier on a collision dataset",
        description="Trains timm's vit_tiny_patch16_224 architecture (small overrides, from scratch) on the train "
                    "split, selects the epoch with the best val weighted F1, and writes MODEL (+ .manifest.json, "
                    ".curves.png). Resumes from the last finished epoch when run again.")
    train.add_argument("--data", required=True, help="dataset directory (road dataset generate)")
    train.add_argument("--out", required=True, help="model file to write, e.g. ros_ws/models/judge_intersection.pt")
    train.add_argument("--device", default="cpu", choices=["cpu", "cuda"])
    train.add_argument("--epochs", type=int, default=ClassifierTrainConfig.epochs)
    train.add_argument("--batch-size", type=int, default=ClassifierTrainConfig.batch_size)
    train.add_argument("--lr", type=float, default=ClassifierTrainConfig.lr)
    train.add_argument("--noise-std", type=float, default=ClassifierTrainConfig.noise_std, help="Gaussian-noise augmentation std")
    train.add_argument("--balance", choices=["weights", "sampler", "none"], default=ClassifierTrainConfig.balance,
                       help="remedy for the rare shared class (default: inverse-frequency loss weights)")
    train.add_argument("--seed", type=int, default=0)
    train.add_argument("--no-rotate", action="store_true",
                       help="no rotation augmentation (default: random label-preserving quarter turns of the map)")
    train.add_argument("--crop-px", type=int, default=spec["crop_px"], help="centre crop of the frame [px] (default %(default)s)")
    train.add_argument("--input-px", type=int, default=spec["input_px"], help="network input side [px] (default %(default)s)")
    train.add_argument("--patch-size", type=int, default=model["patch_size"],
                       help="token side in pixels of the stem's output (of the input without a stem); default %(default)s")
    train.add_argument("--depth", type=int, default=model["depth"], help="transformer blocks (default %(default)s)")
    train.add_argument("--embed-dim", type=int, default=model["embed_dim"], help="token width (default %(default)s)")
    train.add_argument("--num-heads", type=int, default=model["num_heads"], help="attention heads (default %(default)s)")
    train.add_argument("--conv-stem", default=None, metavar="W1,W2,..|none",
                       help="channel widths of the stride-2 convolution stem before the transformer (timm HybridEmbed; "
                            "tokens then cover 2**len * patch-size pixels); default "
                            f"{','.join(map(str, model['conv_stem']))}; none: plain patch projection")
    train.add_argument("--fact-weight", type=float, default=ClassifierTrainConfig.fact_weight,
                       help="weight of the auxiliary fact heads' loss (0: none; default %(default)s)")
    train.add_argument("--threads", type=int, default=None, help="torch CPU threads (default: torch's choice)")
    train.add_argument("--run-dir", default=None, help="resumable state + TensorBoard logs (default data/runs/<model>)")
    train.add_argument("--fresh", action="store_true", help="discard the resumable state and start over")
    train.add_argument("--quiet", action="store_true", help="no progress bars")
    train.set_defaults(func=cmd_train)
