"""PointNet++ with multi-scale grouping in plain torch (no custom CUDA ops), so it runs wherever torch runs.

Farthest-point sampling picks indices with ``fpsample`` on CPU numpy (indices carry no gradient); ball query
takes, like the reference CUDA op, the first ``nsample`` points inside the radius in index order and pads
with the first one found. Coordinates are expected normalised (unit max radius), as the radii assume.
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import pairwise

import fpsample
import numpy as np
import torch
from torch import nn


def farthest_point_indices(xyz: torch.Tensor, n: int) -> torch.Tensor:
    """[B, N, 3] -> [B, n] indices of a farthest-point subset (deterministic: starts at point 0)."""
    batch, count, _ = xyz.shape
    if n >= count:
        return torch.arange(count, device=xyz.device).expand(batch, count)
    points = xyz.detach().to("cpu", torch.float32).numpy()
    height = max(1, min(5, int(np.log2(count))))  # kd-tree height; fpsample needs 2**h <= N
    chosen = [
        np.asarray(fpsample.bucket_fps_kdline_sampling(points[b], n, h=height, start_idx=0), dtype=np.int64)
        for b in range(batch)
    ]
    return torch.from_numpy(np.stack(chosen)).to(xyz.device)


def gather(values: torch.Tensor, index: torch.Tensor) -> torch.Tensor:
    """values [B, N, C], index [B, ...] -> [B, ..., C]."""
    batch = values.shape[0]
    flat = index.reshape(batch, -1)
    picked = torch.gather(values, 1, flat.unsqueeze(-1).expand(-1, -1, values.shape[-1]))
    return picked.reshape(*index.shape, values.shape[-1])


def ball_query(xyz: torch.Tensor, centres: torch.Tensor, radius: float, nsample: int) -> torch.Tensor:
    """Indices [B, S, nsample] of the first ``nsample`` points of xyz [B, N, 3] within ``radius`` of each centre."""
    count = xyz.shape[1]
    dist2 = torch.cdist(centres, xyz).square()  # [B, S, N]
    order = torch.arange(count, device=xyz.device).expand_as(dist2)
    candidates = torch.where(dist2 <= radius * radius, order, torch.full_like(order, count))
    k = min(nsample, count)
    first = torch.topk(candidates, k, dim=-1, largest=False, sorted=True).values
    first = torch.where(first == count, first[..., :1], first)  # pad with the first point inside
    if k < nsample:
        first = torch.cat([first, first[..., :1].expand(*first.shape[:-1], nsample - k)], dim=-1)
    return first


class SharedMLP(nn.Module):
    """Per-point Linear + BatchNorm + ReLU layers on channel-last features [..., C].

    Channel-last Linear layers on the flattened points avoid the permutes a 1x1 Conv2d needs and run
    markedly faster on CPU; the maths is the same as the reference 1x1 convolutions.
    """

    def __init__(self, channels: list[int]) -> None:
        super().__init__()
        layers: list[nn.Module] = []
        for c_in, c_out in pairwise(channels):
            layers += [nn.Linear(c_in, c_out, bias=False), nn.BatchNorm1d(c_out), nn.ReLU(inplace=True)]
        self.layers = nn.Sequential(*layers)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.layers(x.reshape(-1, x.shape[-1])).reshape(*x.shape[:-1], -1)


@dataclass(frozen=True)
class MsgSpec:
    """One multi-scale set-abstraction layer: centroids, radii, samples per radius, MLP per radius."""

    centroids: int
    radii: tuple[float, ...]
    nsamples: tuple[int, ...]
    mlps: tuple[tuple[int, ...], ...]

    @property
    def out_channels(self) -> int:
        return sum(mlp[-1] for mlp in self.mlps)


class SetAbstractionMsg(nn.Module):
    """Sample centroids by FPS, group neighbours at several radii, run a shared MLP per radius, max-pool."""

    def __init__(self, spec: MsgSpec, in_channels: int) -> None:
        super().__init__()
        self.spec = spec
        self.mlps = nn.ModuleList(SharedMLP([in_channels + 3, *mlp]) for mlp in spec.mlps)

    def forward(self, xyz: torch.Tensor, features: torch.Tensor | None) -> tuple[torch.Tensor, torch.Tensor]:
        """xyz [B, N, 3], features [B, N, C] or None -> centroids [B, S, 3], features [B, S, C_out]."""
        centres = gather(xyz, farthest_point_indices(xyz, self.spec.centroids))
        outputs = []
        for radius, nsample, mlp in zip(self.spec.radii, self.spec.nsamples, self.mlps):
            index = ball_query(xyz, centres, radius, nsample)
            grouped = gather(xyz, index) - centres.unsqueeze(2)  # [B, S, K, 3], relative to the centroid
            if features is not None:
                grouped = torch.cat([grouped, gather(features, index)], dim=-1)
            outputs.append(mlp(grouped).max(dim=2).values)  # [B, S, C]; max() has a cheap backward
        return centres, torch.cat(outputs, dim=-1)


class GlobalSetAbstraction(nn.Module):
    """The last SA layer: one group holding every point, shared MLP on (xyz, features), global max-pool."""

    def __init__(self, in_channels: int, mlp: tuple[int, ...]) -> None:
        super().__init__()
        self.mlp = SharedMLP([in_channels + 3, *mlp])

    def forward(self, xyz: torch.Tensor, features: torch.Tensor) -> torch.Tensor:
        """xyz [B, S, 3], features [B, S, C] -> [B, C_out]."""
        return self.mlp(torch.cat([xyz, features], dim=-1)).max(dim=1).values


class PointNet2Msg(nn.Module):
    """The two MSG set-abstraction layers that produce point tokens (SA2 centroids and features)."""

    def __init__(self, sa1: MsgSpec, sa2: MsgSpec, in_channels: int) -> None:
        super().__init__()
        self.sa1 = SetAbstractionMsg(sa1, in_channels)
        self.sa2 = SetAbstractionMsg(sa2, sa1.out_channels)
        self.out_channels = sa2.out_channels

    def forward(self, xyz: torch.Tensor, features: torch.Tensor | None) -> tuple[torch.Tensor, torch.Tensor]:
        xyz1, f1 = self.sa1(xyz, features)
        return self.sa2(xyz1, f1)
