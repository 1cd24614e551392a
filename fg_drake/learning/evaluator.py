"""The FoundationGrasp task-oriented grasp evaluator (TGE) and the grasp-scoring model every method shares.

A model scores grasps in two steps so that a robot pays for the object once: ``encode_object`` takes the
object context (cloud, image, texts) and ``score_grasps`` scores any number of grasps X_OG against it.
Two geometry paths implement that interface:

- ``in_cloud`` (the ``faithful`` preset, the paper's design): the gripper's control points join the object
  cloud, so PointNet++ and the geometric branch run once per grasp; only the semantic branch and the
  image / geometric-text context are shared.
- ``cached_object`` (the ``fast`` preset, for robot time): PointNet++ and the geometric branch run once on
  the object alone; each grasp then pools the cached point tokens expressed in its own grasp frame G
  (a grasp-conditioned set abstraction), which costs a few small matrix products per candidate. With
  ``grasp_patch`` > 0 (the ``fast`` preset) each grasp also encodes the raw object points nearest its pads,
  in G: the SA2 tokens summarise 20-80 % of the object's radius each, too coarse to tell a 2 cm handle
  from a 5 cm body, and that local shape decides both stability and, across classes, which part is held.

``point_colour``: every object point also carries its RGB (TaskGrasp's clouds are XYZRGB, and GCNGrasp's
PointNet++ reads them). Parts are often of different materials, so colour marks part boundaries that the shape
alone does not, on classes never seen in training too. Off in both presets (the paper's input is xyz).

``stability_prior``: SimTaskGrasp's labels need a stable grasp *and* the right part (TaskGrasp's humans
labelled grasps that were mostly stable already), so the head may read the task-agnostic sampler's score of
each candidate, which every method has at robot time, and learn the part on top of it.

Semantic branch: instruction tokens are queries of two post-norm decoder layers that inject object then
task description tokens, mean-pooled to ``sem_dim``. Geometric branch: point tokens attend to image tokens
concatenated with the geometric description feature (object, then task), each followed by self-attention
rectification; a global set abstraction pools to ``point_dim`` (300). An MLP on the concatenation gives one
logit; the score is its sigmoid.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field, fields, replace
from itertools import pairwise
from typing import Any

import torch
from torch import nn
from torch.nn import functional as F
from torch.utils.checkpoint import checkpoint

from fg_drake.errors import FgDrakeError
from fg_drake.grasping.gripper import control_points
from fg_drake.learning.pointnet2 import GlobalSetAbstraction, MsgSpec, PointNet2Msg, SharedMLP

FUSIONS: tuple[str, ...] = ("cross_attention", "concat", "film")
GRASP_CONDITIONING: tuple[str, ...] = ("in_cloud", "cached_object")
IMAGE_SOURCES: tuple[str, ...] = ("cnn", "precomputed", "none")
GRIPPER_SCALE = 0.1  # m; grasp-frame coordinates are divided by it so the hand spans about one unit


@dataclass(frozen=True)
class EvaluatorConfig:
    """Sizes and switches of the evaluator; ``PRESETS`` holds the faithful and fast configurations."""

    name: str
    grasp_conditioning: str
    num_points: int
    sa1: MsgSpec
    sa2: MsgSpec
    sa3_mlp: tuple[int, ...]
    point_head: tuple[int, ...]
    point_dim: int = 300
    sem_dim: int = 128
    img_dim: int = 128
    geo_text_dim: int = 128
    heads: int = 8
    ffn_dim: int = 64
    attn_dropout: float = 0.1
    head_dims: tuple[int, ...] = (128, 128, 128)
    head_dropout: float = 0.2
    image_source: str = "cnn"
    image_channels: tuple[int, ...] = (32, 64, 128)
    image_grid: int = 6
    image_token_dim: int = 768  # D_img of precomputed (e.g. CLIP) image tokens
    text_dim: int = 384
    text_lengths: dict[str, int] = field(
        default_factory=lambda: {"instruction": 21, "object": 300, "task": 200, "geometric": 128}
    )
    semantic: bool = True
    geometric: bool = True
    object_knowledge: bool = True
    task_knowledge: bool = True
    fusion: str = "cross_attention"
    grasp_patch: int = 0  # object points nearest the pads encoded per grasp in G (cached_object only; 0 = off)
    grasp_patch_mlp: tuple[int, ...] = (32, 64, 128)
    stability_prior: bool = False  # the head also reads the sampler's stability score of each grasp
    point_colour: bool = False  # PointNet++ (and the grasp patch) read each object point's RGB (TaskGrasp's XYZRGB)

    @property
    def geo_dim(self) -> int:
        """Width of the geometric branch's tokens: image channels plus geometric-text channels."""
        return self.img_dim + self.geo_text_dim

    def validate(self) -> None:
        choices = {
            "fusion": (self.fusion, FUSIONS),
            "grasp_conditioning": (self.grasp_conditioning, GRASP_CONDITIONING),
            "image_source": (self.image_source, IMAGE_SOURCES),
        }
        for key, (value, allowed) in choices.items():
            if value not in allowed:
                raise FgDrakeError(f"evaluator config '{self.name}': {key} must be one of {allowed}, got '{value}'")
        if self.grasp_patch < 0 or (self.grasp_patch and self.grasp_conditioning != "cached_object"):
            raise FgDrakeError(f"evaluator config '{self.name}': grasp_patch {self.grasp_patch} needs "
                               f"grasp_conditioning 'cached_object' and must be >= 0")
        for key, dim in (("sem_dim", self.sem_dim), ("geo_dim", self.geo_dim)):
            if dim % self.heads:
                raise FgDrakeError(f"evaluator config '{self.name}': {key} {dim} is not divisible by {self.heads} heads")


PRESETS: dict[str, EvaluatorConfig] = {
    "faithful": EvaluatorConfig(
        name="faithful",
        grasp_conditioning="in_cloud",
        num_points=4096,
        sa1=MsgSpec(512, (0.1, 0.2, 0.4), (16, 32, 128), ((32, 32, 64), (64, 64, 128), (64, 96, 128))),
        sa2=MsgSpec(128, (0.2, 0.4, 0.8), (32, 64, 128), ((64, 64, 128), (128, 128, 256), (128, 128, 256))),
        sa3_mlp=(256, 512, 1024),
        point_head=(512,),
    ),
    "fast": EvaluatorConfig(
        name="fast",
        grasp_conditioning="cached_object",
        num_points=1024,
        sa1=MsgSpec(256, (0.1, 0.2, 0.4), (8, 16, 32), ((16, 16, 32), (32, 32, 64), (32, 48, 64))),
        sa2=MsgSpec(64, (0.2, 0.4, 0.8), (16, 32, 64), ((32, 32, 64), (64, 64, 128), (64, 64, 128))),
        sa3_mlp=(128, 256),
        point_head=(),
        img_dim=64,
        geo_text_dim=64,
        image_channels=(16, 32, 64),
        text_lengths={"instruction": 21, "object": 128, "task": 96, "geometric": 96},
        grasp_patch=64,
    ),
}

ABLATIONS: dict[str, dict[str, Any]] = {
    "no_semantic": {"semantic": False},
    "no_geometric": {"geometric": False},
    "no_image": {"image_source": "none"},
    "no_object_knowledge": {"object_knowledge": False},
    "no_task_knowledge": {"task_knowledge": False},
    "fusion_concat": {"fusion": "concat"},
    "fusion_film": {"fusion": "film"},
}


def preset(name: str, ablations: tuple[str, ...] = (), **overrides: Any) -> EvaluatorConfig:
    """A preset with ablation switches (keys of ``ABLATIONS``) and field overrides applied."""
    if name not in PRESETS:
        raise FgDrakeError(f"evaluator config must be one of {sorted(PRESETS)}, got '{name}'")
    changes: dict[str, Any] = {}
    for ablation in ablations:
        if ablation not in ABLATIONS:
            raise FgDrakeError(f"unknown ablation '{ablation}'; choose from {sorted(ABLATIONS)}")
        changes.update(ABLATIONS[ablation])
    config = replace(PRESETS[name], **changes, **overrides)
    config.validate()
    return config


def config_to_dict(config: EvaluatorConfig) -> dict[str, Any]:
    return asdict(config)


def config_from_dict(data: dict[str, Any]) -> EvaluatorConfig:
    """Inverse of :func:`config_to_dict` (JSON turns tuples into lists; they are turned back)."""
    def spec(d: dict[str, Any]) -> MsgSpec:
        return MsgSpec(d["centroids"], tuple(d["radii"]), tuple(d["nsamples"]), tuple(tuple(m) for m in d["mlps"]))

    values = dict(data)
    values["sa1"], values["sa2"] = spec(values["sa1"]), spec(values["sa2"])
    for key in ("sa3_mlp", "point_head", "head_dims", "image_channels", "grasp_patch_mlp"):
        if key in values:  # configs written before a field existed take its default
            values[key] = tuple(values[key])
    try:
        config = EvaluatorConfig(**values)
    except TypeError as error:
        raise FgDrakeError(f"evaluator config has unknown or missing keys: {error}") from error
    config.validate()
    return config


@dataclass
class TokenBatch:
    """Padded text token features [B, L, D] and their mask [B, L] (True = real token)."""

    tokens: torch.Tensor
    mask: torch.Tensor

    def pooled(self) -> torch.Tensor:
        return masked_mean(self.tokens, self.mask)

    def to(self, device: torch.device | str) -> TokenBatch:
        return TokenBatch(self.tokens.to(device), self.mask.to(device))


@dataclass
class ObjectInputs:
    """Everything a method may use about one object-task context (no grasp), batched over B contexts.

    points: [B, N, 3] object cloud in O (m). colours: [B, N, 3] their RGB in [0, 1] for a ``point_colour``
    model, else [B, N, 0]. image: [B, 3, H, W] in [0, 1] for the CNN, or [B, T, D_img]
    precomputed image tokens. Texts: the instruction, semantic and geometric descriptions of the class and
    the task. class_ids / task_ids index the training vocabulary (0 = unknown); class_words / task_words are
    text-encoder embeddings of the names (for the word-embedding and graph baselines).
    """

    points: torch.Tensor
    colours: torch.Tensor
    image: torch.Tensor
    instruction: TokenBatch
    object_semantic: TokenBatch
    task_semantic: TokenBatch
    object_geometric: TokenBatch
    task_geometric: TokenBatch
    class_ids: torch.Tensor
    task_ids: torch.Tensor
    class_words: torch.Tensor
    task_words: torch.Tensor

    @property
    def batch_size(self) -> int:
        return self.points.shape[0]

    def to(self, device: torch.device | str) -> ObjectInputs:
        """The same inputs on another device (training and scoring on a GPU)."""
        return ObjectInputs(**{f.name: getattr(self, f.name).to(device) for f in fields(self)})


def masked_mean(tokens: torch.Tensor, mask: torch.Tensor | None) -> torch.Tensor:
    """Mean over the token axis counting only real tokens: [B, L, D] -> [B, D]."""
    if mask is None:
        return tokens.mean(dim=1)
    weights = mask.to(tokens.dtype).unsqueeze(-1)
    return (tokens * weights).sum(dim=1) / weights.sum(dim=1).clamp_min(1.0)


def mlp(dims: list[int], dropout: float = 0.0, last_plain: bool = True) -> nn.Sequential:
    """Linear + BatchNorm + ReLU (+ dropout) stack; the last layer stays plain when ``last_plain``."""
    layers: list[nn.Module] = []
    for i, (d_in, d_out) in enumerate(pairwise(dims)):
        if last_plain and i == len(dims) - 2:
            layers.append(nn.Linear(d_in, d_out))
            break
        layers += [nn.Linear(d_in, d_out, bias=False), nn.BatchNorm1d(d_out), nn.ReLU(inplace=True)]
        if dropout:
            layers.append(nn.Dropout(dropout))
    return nn.Sequential(*layers)


class Fusion(nn.Module):
    """How queries take in a context: multi-head cross-attention, or (ablations) concatenation or FiLM of
    the pooled context. Returns the update that the block adds residually."""

    def __init__(self, kind: str, dim: int, context_dim: int, heads: int, dropout: float) -> None:
        super().__init__()
        self.kind = kind
        if kind == "cross_attention":
            self.op = nn.MultiheadAttention(
                dim, heads, dropout=dropout, kdim=context_dim, vdim=context_dim, batch_first=True
            )
        elif kind == "concat":
            self.op = nn.Linear(dim + context_dim, dim)
        elif kind == "film":
            self.op = nn.Linear(context_dim, 2 * dim)
        else:
            raise FgDrakeError(f"fusion must be one of {FUSIONS}, got '{kind}'")

    def forward(self, x: torch.Tensor, context: torch.Tensor, mask: torch.Tensor | None) -> torch.Tensor:
        if self.kind == "cross_attention":
            padding = None if mask is None else ~mask
            return self.op(x, context, context, key_padding_mask=padding, need_weights=False)[0]
        pooled = masked_mean(context, mask).unsqueeze(1)
        if self.kind == "concat":
            return self.op(torch.cat([x, pooled.expand(-1, x.shape[1], -1)], dim=-1))
        gamma, beta = self.op(pooled).chunk(2, dim=-1)
        return gamma * x + beta


class AttentionBlock(nn.Module):
    """Post-norm Transformer block: x = LN(x + fuse(x, context)); x = LN(x + FFN(x)).

    With no context given it is self-attention (the geometric branch's rectification layer).
    """

    def __init__(self, config: EvaluatorConfig, dim: int, context_dim: int, fusion: str) -> None:
        super().__init__()
        self.fusion = Fusion(fusion, dim, context_dim, config.heads, config.attn_dropout)
        self.norm1, self.norm2 = nn.LayerNorm(dim), nn.LayerNorm(dim)
        self.ffn = nn.Sequential(
            nn.Linear(dim, config.ffn_dim), nn.ReLU(inplace=True), nn.Dropout(config.attn_dropout),
            nn.Linear(config.ffn_dim, dim),
        )
        self.dropout = nn.Dropout(config.attn_dropout)

    def forward(
        self, x: torch.Tensor, context: torch.Tensor | None = None, mask: torch.Tensor | None = None
    ) -> torch.Tensor:
        context = x if context is None else context
        x = self.norm1(x + self.dropout(self.fusion(x, context, mask)))
        return self.norm2(x + self.dropout(self.ffn(x)))


class SemanticBranch(nn.Module):
    """TGE_sem: instruction tokens take in object then task description tokens; mean-pooled instruction."""

    def __init__(self, config: EvaluatorConfig) -> None:
        super().__init__()
        self.config = config
        d = config.sem_dim
        self.instruction = nn.Linear(config.text_dim, d)
        self.object_text = nn.Linear(config.text_dim, d)
        self.task_text = nn.Linear(config.text_dim, d)
        self.object_layer = AttentionBlock(config, d, d, config.fusion)
        self.task_layer = AttentionBlock(config, d, d, config.fusion)
        self.out_dim = d

    def forward(self, obj: ObjectInputs) -> torch.Tensor:
        x = self.instruction(obj.instruction.tokens)
        if self.config.object_knowledge:
            x = self.object_layer(x, self.object_text(obj.object_semantic.tokens), obj.object_semantic.mask)
        if self.config.task_knowledge:
            x = self.task_layer(x, self.task_text(obj.task_semantic.tokens), obj.task_semantic.mask)
        return masked_mean(x, obj.instruction.mask)


class ImageTokens(nn.Module):
    """Image tokens [B, T, img_dim]: a small CNN trained with the evaluator on the object crop; a
    projection of precomputed tokens (CLIP patch features) when ``image_source`` is ``precomputed``; or,
    with ``none``, one token of zeros, so the geometric branch attends to the geometric description alone
    (a CNN learned from scratch does not carry over to unseen classes: docs/results.md)."""

    def __init__(self, config: EvaluatorConfig) -> None:
        super().__init__()
        self.config = config
        if config.image_source == "precomputed":
            self.project = nn.Linear(config.image_token_dim, config.img_dim)
            return
        if config.image_source == "none":
            return
        layers: list[nn.Module] = []
        c_in = 3
        for i, c_out in enumerate(config.image_channels):
            k = 5 if i == 0 else 3
            layers += [nn.Conv2d(c_in, c_out, k, stride=2, padding=k // 2, bias=False), nn.BatchNorm2d(c_out),
                       nn.ReLU(inplace=True)]
            c_in = c_out
        layers.append(nn.Conv2d(c_in, config.img_dim, 1))
        self.cnn = nn.Sequential(*layers)
        self.position = nn.Parameter(torch.zeros(1, config.image_grid**2, config.img_dim))
        nn.init.normal_(self.position, std=0.02)

    def forward(self, image: torch.Tensor) -> torch.Tensor:
        if self.config.image_source == "precomputed":
            return self.project(image)
        if self.config.image_source == "none":
            return image.new_zeros(image.shape[0], 1, self.config.img_dim)
        mean = image.new_tensor([0.485, 0.456, 0.406]).view(1, 3, 1, 1)
        std = image.new_tensor([0.229, 0.224, 0.225]).view(1, 3, 1, 1)
        features = F.adaptive_avg_pool2d(self.cnn((image - mean) / std), self.config.image_grid)
        return features.flatten(2).transpose(1, 2) + self.position


class GeometricBranch(nn.Module):
    """TGE_geo's fusion: point tokens attend to [image tokens | geometric description] (object, then task),
    each cross-attention followed by self-attention rectification."""

    def __init__(self, config: EvaluatorConfig) -> None:
        super().__init__()
        self.config = config
        self.image = ImageTokens(config)
        self.object_text = nn.Linear(config.text_dim, config.geo_text_dim)
        self.task_text = nn.Linear(config.text_dim, config.geo_text_dim)
        d = config.geo_dim
        self.cross = nn.ModuleList(AttentionBlock(config, d, d, config.fusion) for _ in range(2))
        self.rectify = nn.ModuleList(AttentionBlock(config, d, d, "cross_attention") for _ in range(2))

    def contexts(self, obj: ObjectInputs) -> list[torch.Tensor]:
        """The two context token sets [B, T, geo_dim]; a switched-off knowledge source contributes zeros."""
        image = self.image(obj.image)
        result = []
        for text, projection, enabled in (
            (obj.object_geometric, self.object_text, self.config.object_knowledge),
            (obj.task_geometric, self.task_text, self.config.task_knowledge),
        ):
            feature = projection(text.pooled())
            if not enabled:
                feature = torch.zeros_like(feature)
            result.append(torch.cat([image, feature.unsqueeze(1).expand(-1, image.shape[1], -1)], dim=-1))
        return result

    def fuse(self, tokens: torch.Tensor, contexts: list[torch.Tensor]) -> torch.Tensor:
        for cross, rectify, context in zip(self.cross, self.rectify, contexts):
            tokens = rectify(cross(tokens, context))
        return tokens


def normalise(points: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """Centre on the centroid and scale to unit max radius: returns (normalised, centre [B,1,3], scale [B,1,1])."""
    centre = points.mean(dim=1, keepdim=True)
    scale = (points - centre).norm(dim=-1, keepdim=True).amax(dim=1, keepdim=True).clamp_min(1e-6)
    return (points - centre) / scale, centre, scale


def gripper_points_in_object(X_OG: torch.Tensor) -> torch.Tensor:
    """The six control points of each grasp in O: [..., 4, 4] -> [..., 6, 3]."""
    p_GC = X_OG.new_tensor(control_points())
    return p_GC @ X_OG[..., :3, :3].transpose(-1, -2) + X_OG[..., None, :3, 3]


class _Geometry(nn.Module):
    """Shared parts of both geometry paths: PointNet++ tokens, optional geometric branch, global pooling."""

    def __init__(self, config: EvaluatorConfig, point_channels: int, pool_extra: int) -> None:
        super().__init__()
        self.config = config
        self.backbone = PointNet2Msg(config.sa1, config.sa2, point_channels)
        self.project = nn.Linear(self.backbone.out_channels, config.geo_dim)
        self.branch = GeometricBranch(config) if config.geometric else None
        self.pool = GlobalSetAbstraction(config.geo_dim + pool_extra, config.sa3_mlp)
        self.head = mlp([config.sa3_mlp[-1], *config.point_head, config.point_dim], last_plain=False)
        self.out_dim = config.point_dim

    def contexts(self, obj: ObjectInputs) -> list[torch.Tensor] | None:
        return None if self.branch is None else self.branch.contexts(obj)

    def tokens(self, xyz: torch.Tensor, features: torch.Tensor | None, contexts: list[torch.Tensor] | None
               ) -> tuple[torch.Tensor, torch.Tensor]:
        """PointNet++ SA1+SA2 -> projected tokens, fused with the geometric contexts when the branch is on."""
        centres, raw = self.backbone(xyz, features)
        tokens = self.project(raw)
        if self.branch is not None and contexts is not None:
            tokens = self.branch.fuse(tokens, contexts)
        return centres, tokens


class InCloudGeometry(_Geometry):
    """Paper design: control points appended to the object cloud with a 0/1 feature; one pass per grasp."""

    # Clouds per PointNet++ pass: validation scores 16 pairs x 25 grasps at once, and at the faithful sizes 100
    # clouds' activations took more than 24 GB. Chunking changes no score (each cloud's pass is its own). With
    # gradients on, each chunk's activations are recomputed in the backward pass instead of kept, so training on
    # pairs (all of a pair's grasps per item) fits too.
    clouds_per_pass = 16

    def __init__(self, config: EvaluatorConfig) -> None:
        super().__init__(config, point_channels=1 + 3 * config.point_colour, pool_extra=0)

    def encode(self, obj: ObjectInputs) -> dict[str, Any]:
        return {"points": obj.points, "colours": obj.colours, "contexts": self.contexts(obj)}

    def score(self, state: dict[str, Any], X_OG: torch.Tensor) -> torch.Tensor:
        points: torch.Tensor = state["points"]
        batch, grasps = X_OG.shape[:2]
        gripper = gripper_points_in_object(X_OG)  # [B, G, 6, 3]
        cloud = torch.cat([points.unsqueeze(1).expand(-1, grasps, -1, -1), gripper], dim=2).flatten(0, 1)
        flags = torch.zeros(*cloud.shape[:2], 1, dtype=cloud.dtype, device=cloud.device)
        flags[:, points.shape[1]:] = 1.0
        colours: torch.Tensor = state["colours"]  # the gripper's points are black
        colours = torch.cat([colours, colours.new_zeros(batch, gripper.shape[2], colours.shape[-1])], dim=1)
        flags = torch.cat([flags, colours.repeat_interleave(grasps, dim=0)], dim=-1)
        xyz, _, _ = normalise(cloud)
        contexts = state["contexts"]
        if contexts is not None:
            contexts = [c.repeat_interleave(grasps, dim=0) for c in contexts]
        recompute = torch.is_grad_enabled() and len(xyz) > self.clouds_per_pass
        features = []
        for start in range(0, len(xyz), self.clouds_per_pass):
            part = slice(start, start + self.clouds_per_pass)
            args = (xyz[part], flags[part], *([] if contexts is None else [c[part] for c in contexts]))
            features.append(checkpoint(self._clouds, *args, use_reentrant=False) if recompute else self._clouds(*args))
        return torch.cat(features).view(batch, grasps, -1)

    def _clouds(self, xyz: torch.Tensor, flags: torch.Tensor, *contexts: torch.Tensor) -> torch.Tensor:
        centres, tokens = self.tokens(xyz, flags, list(contexts) or None)
        return self.head(self.pool(centres, tokens))


class GraspPatch(nn.Module):
    """The ``k`` object points nearest the pads' centre (G's origin), in G scaled by GRIPPER_SCALE, with their
    colours when the model reads them, through a shared MLP and a max-pool: the local shape (and material) the
    fingers close on, [B, N, 3] x [B, N, C] x [B, G, 4, 4] -> [B, G, D]."""

    def __init__(self, k: int, channels: tuple[int, ...], colour_channels: int = 0) -> None:
        super().__init__()
        self.k = k
        self.mlp = SharedMLP([3 + colour_channels, *channels])
        self.out_dim = channels[-1]

    def forward(self, points_O: torch.Tensor, colours: torch.Tensor, X_OG: torch.Tensor) -> torch.Tensor:
        p_GP = (points_O.unsqueeze(1) - X_OG[..., None, :3, 3]) @ X_OG[..., :3, :3] / GRIPPER_SCALE
        nearest = p_GP.norm(dim=-1).topk(min(self.k, points_O.shape[1]), dim=-1, largest=False).indices
        grasps = X_OG.shape[1]
        values = torch.cat([p_GP, colours.unsqueeze(1).expand(-1, grasps, -1, -1)], dim=-1)
        patch = torch.gather(values, 2, nearest.unsqueeze(-1).expand(-1, -1, -1, values.shape[-1]))  # [B, G, k, 3+C]
        return self.mlp(patch).max(dim=2).values


class CachedObjectGeometry(_Geometry):
    """Fast design: object tokens computed once; each grasp pools them in its own frame G (scaled by
    GRIPPER_SCALE) plus their normalised object coordinates, through the global set abstraction, and
    (``grasp_patch``) encodes the object points nearest its pads."""

    def __init__(self, config: EvaluatorConfig) -> None:
        colour_channels = 3 * config.point_colour
        super().__init__(config, point_channels=colour_channels, pool_extra=3)
        self.patch = (GraspPatch(config.grasp_patch, config.grasp_patch_mlp, colour_channels) if config.grasp_patch
                      else None)
        if self.patch is not None:
            self.out_dim += self.patch.out_dim

    def encode(self, obj: ObjectInputs) -> dict[str, Any]:
        xyz, centre, scale = normalise(obj.points)
        centres, tokens = self.tokens(xyz, obj.colours if self.config.point_colour else None, self.contexts(obj))
        return {"centres_O": centres * scale + centre, "centres": centres, "tokens": tokens, "points": obj.points,
                "colours": obj.colours}

    def score(self, state: dict[str, Any], X_OG: torch.Tensor) -> torch.Tensor:
        batch, grasps = X_OG.shape[:2]
        R_OG, p_OG = X_OG[..., :3, :3], X_OG[..., :3, 3]
        p_OT = state["centres_O"].unsqueeze(1)  # token centres in O: [B, 1, S, 3]
        p_GT = (p_OT - p_OG.unsqueeze(2)) @ R_OG / GRIPPER_SCALE  # rows are (R_OG^T (p - p_OG))^T
        features = torch.cat(
            [state["centres"].unsqueeze(1).expand(-1, grasps, -1, -1), state["tokens"].unsqueeze(1).expand(
                -1, grasps, -1, -1)], dim=-1,
        )
        pooled = self.head(self.pool(p_GT.flatten(0, 1), features.flatten(0, 1))).view(batch, grasps, -1)
        if self.patch is None:
            return pooled
        return torch.cat([pooled, self.patch(state["points"], state["colours"], X_OG)], dim=-1)


@dataclass
class ObjectEncoding:
    """What ``encode_object`` caches for one batch of object contexts."""

    geometry: dict[str, Any]
    context: torch.Tensor | None


class GraspScorer(nn.Module):
    """Geometry path + an optional context encoder (semantic branch or a baseline's class/task embedding)
    + the final MLP. All learned methods are this module with different parts."""

    def __init__(self, config: EvaluatorConfig, context: nn.Module | None) -> None:
        super().__init__()
        config.validate()
        self.config = config
        geometry_class = InCloudGeometry if config.grasp_conditioning == "in_cloud" else CachedObjectGeometry
        self.geometry = geometry_class(config)
        self.context = context
        in_dim = self.geometry.out_dim + (0 if context is None else context.out_dim) + int(config.stability_prior)
        self.head = mlp([in_dim, *config.head_dims, 1], dropout=config.head_dropout)

    def encode_object(self, obj: ObjectInputs) -> ObjectEncoding:
        context = None if self.context is None else self.context(obj)
        return ObjectEncoding(self.geometry.encode(obj), context)

    def score_grasps(self, encoding: ObjectEncoding, X_OG: torch.Tensor,
                     sampler_scores: torch.Tensor | None = None) -> torch.Tensor:
        """Logits [B, G] of grasps X_OG [B, G, 4, 4] against encoded objects; ``sampler_scores`` [B, G] in
        [0, 1] are read only by a ``stability_prior`` model, which needs them."""
        batch, grasps = X_OG.shape[:2]
        features = self.geometry.score(encoding.geometry, X_OG.to(torch.float32))
        if encoding.context is not None:
            features = torch.cat([features, encoding.context.unsqueeze(1).expand(-1, grasps, -1)], dim=-1)
        if self.config.stability_prior:
            if sampler_scores is None or sampler_scores.shape != X_OG.shape[:2]:
                raise FgDrakeError(f"evaluator '{self.config.name}' reads the sampler's score of every grasp "
                                   f"(stability_prior): pass sampler_scores of shape {tuple(X_OG.shape[:2])}")
            features = torch.cat([features, sampler_scores.to(features).unsqueeze(-1)], dim=-1)
        return self.head(features.flatten(0, 1)).view(batch, grasps)

    def forward(self, obj: ObjectInputs, X_OG: torch.Tensor, sampler_scores: torch.Tensor | None = None
                ) -> torch.Tensor:
        """Logits [B] of one grasp X_OG [B, 4, 4] per object context (the training path)."""
        scores = None if sampler_scores is None else sampler_scores.unsqueeze(1)
        return self.score_grasps(self.encode_object(obj), X_OG.unsqueeze(1), scores).squeeze(1)


def foundationgrasp(config: EvaluatorConfig) -> GraspScorer:
    """FoundationGrasp's TGE with the config's ablation switches."""
    return GraspScorer(config, SemanticBranch(config) if config.semantic else None)


def count_parameters(model: nn.Module) -> int:
    return sum(p.numel() for p in model.parameters() if p.requires_grad)

