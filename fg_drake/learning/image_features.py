"""Precomputed image tokens for the evaluator's geometric branch: a frozen CLIP's patch features of each crop.

The paper's geometric branch attends to a pretrained vision encoder's image features. The default CNN learns
its tokens from scratch on the training classes' crops, and what it learns does not carry over to unseen
classes (docs/results.md, "What costs FoundationGrasp on held-out classes"). With ``image_source:
precomputed`` the tokens are instead a local CLIP's last-layer patch features pooled to the config's
``image_grid``; the evaluator learns only their projection. Nothing downloads: the CLIP folder is the user's.

A crop is encoded once. Tokens are kept in memory by the crop's content hash and, with an ``EncodingCache``,
on disk (one file per crop, grid and encoder), so a second run, the evaluation and the trials encode only
crops they have not met.
"""

from __future__ import annotations

import hashlib
from collections.abc import Iterable
from pathlib import Path
from typing import Any, Protocol

import numpy as np
import torch

from fg_drake.errors import FgDrakeError
from fg_drake.learning.evaluator import EvaluatorConfig
from fg_drake.learning.text_features import TokenCache

ENCODE_CHUNK = 64  # crops per CLIP pass


class ImageTokenEncoder(Protocol):
    """fg_drake.knowledge.encoders.ClipEncoder's image-token interface."""

    identity: str
    image_token_dim: int

    def encode_image_tokens(self, images: torch.Tensor, grid: int) -> torch.Tensor: ...


def crop_key(crop: np.ndarray) -> str:
    """Content hash of a [3, H, W] uint8 crop: the same pixels are the same tokens."""
    crop = np.ascontiguousarray(crop)
    return hashlib.blake2b(crop.tobytes() + repr(crop.shape).encode(), digest_size=16).hexdigest()


class _CropsByKey:
    """The text-encoder interface over crops, so the string-keyed ``EncodingCache`` stores crop tokens: the
    "texts" are crop keys and ``max_length`` is the token count (grid**2)."""

    def __init__(self, encoder: ImageTokenEncoder, grid: int, crops: dict[str, np.ndarray]) -> None:
        self.identity = f"{encoder.identity}:patch-tokens-grid{grid}"
        self.dim = int(encoder.image_token_dim)
        self._encoder, self._grid, self._crops = encoder, grid, crops

    def encode(self, keys: list[str], max_length: int) -> tuple[torch.Tensor, torch.Tensor]:
        images = torch.from_numpy(np.stack([self._crops[k] for k in keys])).float() / 255.0
        tokens = self._encoder.encode_image_tokens(images, self._grid)
        return tokens, torch.ones(tokens.shape[:2], dtype=torch.bool)


class ImageFeatures:
    """Image tokens [T, D] of crops, encoded once per (crop, grid) and held in float16."""

    def __init__(self, encoder: ImageTokenEncoder, cache: TokenCache | None = None) -> None:
        self.encoder, self.cache = encoder, cache
        self.identity, self.dim = encoder.identity, int(encoder.image_token_dim)
        self._table: dict[tuple[str, int], torch.Tensor] = {}

    def add(self, crops: Iterable[np.ndarray], grid: int) -> list[str]:
        """Encode the [3, H, W] uint8 crops not in the table yet, in chunks; returns every crop's key."""
        crops = list(crops)
        keys = [crop_key(crop) for crop in crops]
        pending = {key: crop for key, crop in zip(keys, crops) if (key, grid) not in self._table}
        missing, source = list(pending), _CropsByKey(self.encoder, grid, pending)
        for start in range(0, len(missing), ENCODE_CHUNK):
            chunk = missing[start : start + ENCODE_CHUNK]
            if self.cache is not None:
                tokens, _ = self.cache.encode(source, chunk, grid * grid)
            else:
                tokens, _ = source.encode(chunk, grid * grid)
            for key, row in zip(chunk, tokens):
                self._table[(key, grid)] = row.to(torch.float16)
        return keys

    def batch(self, crops: list[np.ndarray], grid: int) -> torch.Tensor:
        """[B, grid**2, D] tokens of the crops (those not met before are encoded now)."""
        return torch.stack([self._table[(key, grid)].float() for key in self.add(crops, grid)])


def check_image_encoder(checkpoint: Path | str, meta: dict[str, Any], config: EvaluatorConfig,
                        images: ImageFeatures | None) -> None:
    """A checkpoint that reads precomputed image tokens scores only with the CLIP it was trained on."""
    if config.image_source != "precomputed":
        return
    recorded = meta.get("image_encoder")
    if images is None:
        raise FgDrakeError(f"checkpoint {checkpoint} reads the image tokens of the CLIP '{recorded}': configure "
                           f"those local weights (--image-encoder-path, or tog.clip_path in a scenario)")
    if images.identity != recorded:
        raise FgDrakeError(f"checkpoint {checkpoint} was trained on the image tokens of the CLIP '{recorded}', "
                           f"the configured one is '{images.identity}'")
