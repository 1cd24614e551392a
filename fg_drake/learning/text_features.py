"""Frozen-encoder text features held in memory for training and evaluation, encoded once per text.

Training draws a paragraph per class and per task and an instruction for every item; re-running the text
encoder per batch would dominate a CPU epoch. Every text that can be drawn is encoded up front (through the
knowledge layer's on-disk ``EncodingCache`` when one is given, so a second run encodes nothing) and kept as
its real tokens in float16. Texts whose consumer only uses the mean (geometric descriptions, names) are
stored pooled, one vector each.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Protocol

import torch

from fg_drake.learning.evaluator import TokenBatch

ENCODE_CHUNK = 256


class TextEncoder(Protocol):
    """The knowledge layer's encoder protocol (fg_drake.knowledge.encoders.TextEncoder)."""

    dim: int
    identity: str

    def encode(self, texts: list[str], max_length: int) -> tuple[torch.Tensor, torch.Tensor]: ...


class TokenCache(Protocol):
    """fg_drake.knowledge.encoders.EncodingCache: encode through an on-disk cache."""

    def encode(self, encoder: TextEncoder, texts: list[str], max_length: int
               ) -> tuple[torch.Tensor, torch.Tensor]: ...


class TextFeatures:
    """Token features (or pooled vectors) of texts, keyed by (text, max_length, pooled)."""

    def __init__(self, encoder: TextEncoder, cache: TokenCache | None = None) -> None:
        self.encoder = encoder
        self.cache = cache
        self.dim = int(encoder.dim)
        self._table: dict[tuple[str, int, bool], torch.Tensor] = {}

    def _encode(self, texts: list[str], max_length: int) -> tuple[torch.Tensor, torch.Tensor]:
        if self.cache is not None:
            return self.cache.encode(self.encoder, texts, max_length)
        return self.encoder.encode(texts, max_length)

    def add(self, texts: Iterable[str], max_length: int, pooled: bool = False) -> None:
        """Encode the texts not in the table yet (in chunks, so memory stays bounded)."""
        missing = list(dict.fromkeys(t for t in texts if (t, max_length, pooled) not in self._table))
        for start in range(0, len(missing), ENCODE_CHUNK):
            chunk = missing[start : start + ENCODE_CHUNK]
            tokens, mask = self._encode(chunk, max_length)
            tokens, mask = torch.as_tensor(tokens, dtype=torch.float32), torch.as_tensor(mask, dtype=torch.bool)
            for text, row, row_mask in zip(chunk, tokens, mask):
                real = row[row_mask] if row_mask.any() else row[:1]
                value = real.mean(dim=0, keepdim=True) if pooled else real
                self._table[(text, max_length, pooled)] = value.to(torch.float16)

    def get(self, text: str, max_length: int, pooled: bool = False) -> torch.Tensor:
        """[L, D] real tokens (or [1, D] pooled) of a text added before."""
        try:
            return self._table[(text, max_length, pooled)]
        except KeyError:
            raise KeyError(f"text not encoded (max_length {max_length}, pooled {pooled}): {text[:60]!r}") from None

    def batch(self, texts: list[str], max_length: int, pooled: bool = False) -> TokenBatch:
        """Padded TokenBatch of texts added before."""
        rows = [self.get(t, max_length, pooled) for t in texts]
        length = max(r.shape[0] for r in rows)
        tokens = torch.zeros(len(rows), length, self.dim)
        mask = torch.zeros(len(rows), length, dtype=torch.bool)
        for i, row in enumerate(rows):
            tokens[i, : row.shape[0]] = row.float()
            mask[i, : row.shape[0]] = True
        return TokenBatch(tokens, mask)

    def vectors(self, texts: list[str], max_length: int) -> torch.Tensor:
        """[B, D] pooled vectors of texts added with ``pooled=True``."""
        return torch.cat([self.get(t, max_length, pooled=True).float() for t in texts], dim=0)
