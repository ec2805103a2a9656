"""Atomic file writes for long jobs: a temporary file in the same folder, fsync, rename.

An interrupted writer leaves either the old file or the new one, never a torn one.
"""

from __future__ import annotations

import hashlib
import io
import json
import os
from pathlib import Path


def write_bytes(path: str | Path, data: bytes) -> None:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.tmp{os.getpid()}")
    try:
        with open(tmp, "wb") as handle:
            handle.write(data)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()


def write_json(path: str | Path, document) -> None:
    write_bytes(path, (json.dumps(document, indent=2, sort_keys=True) + "\n").encode())


def write_figure(figure, path: str | Path, **savefig_kwargs) -> Path:
    """A matplotlib figure in the format of ``path``'s suffix (a plot read while it is rewritten is
    never half a file); ``savefig_kwargs`` as matplotlib takes them (dpi, bbox_inches)."""
    path = Path(path)
    buffer = io.BytesIO()
    figure.savefig(buffer, format=path.suffix.lstrip(".") or "png", **savefig_kwargs)
    write_bytes(path, buffer.getvalue())
    return path


def write_image(path: str | Path, image_bgr) -> Path:
    """An H x W x 3 BGR uint8 array as an image file in the format of ``path``'s suffix (OpenCV)."""
    import cv2

    path = Path(path)
    try:
        ok, encoded = cv2.imencode(path.suffix or ".png", image_bgr)
    except cv2.error:  # no encoder for the suffix
        ok = False
    if not ok:
        raise ValueError(f"OpenCV cannot encode a {image_bgr.dtype} {image_bgr.shape} image as {path.suffix or '.png'} ({path})")
    write_bytes(path, encoded.tobytes())
    return path


def copy_file(source: str | Path, target: str | Path) -> Path:
    """``source``'s bytes into ``target`` (a copy read while it is made is never half a file)."""
    write_bytes(target, Path(source).read_bytes())
    return Path(target)


def torch_save(document, path: str | Path) -> None:
    import torch

    buffer = io.BytesIO()
    torch.save(document, buffer)
    write_bytes(path, buffer.getvalue())


def sha256(path: str | Path) -> str:
    """Hex sha256 of a file, read in 1 MB blocks (for manifests)."""
    digest = hashlib.sha256()
    with open(path, "rb") as handle:
        for block in iter(lambda: handle.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()
