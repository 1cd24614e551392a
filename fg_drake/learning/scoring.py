"""Robot-time scoring with a trained checkpoint: one object, one task, many candidate grasps.

This is what the perception system calls: it turns a segmented cloud, an object crop and an instruction
into the evaluator's inputs (texts through the knowledge base and the cached text encoder) and returns one
task-compatibility score in [0, 1] per candidate X_OG.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import torch

from fg_drake.errors import FgDrakeError
from fg_drake.learning.baselines import KnownConcepts
from fg_drake.learning.evaluate import model_from_checkpoint
from fg_drake.learning.image_features import ImageFeatures, check_image_encoder
from fg_drake.learning.samples import NAME_LENGTH, Collator, KnowledgeSource, resample, with_colours
from fg_drake.learning.text_features import TextFeatures


class TaskGraspScorer:
    """A loaded evaluator plus the text features it needs; ``score`` encodes the object once per call."""

    def __init__(self, checkpoint: Path, features: TextFeatures, knowledge: KnowledgeSource, seed: int = 0,
                 device: str = "cpu", images: ImageFeatures | None = None) -> None:
        """``images``: the CLIP image tokens of a checkpoint that reads them (the CLIP it was trained on)."""
        self.device = device
        self.model, meta = model_from_checkpoint(checkpoint, device)
        check_image_encoder(checkpoint, meta, self.model.config, images)
        if features.dim != self.model.config.text_dim:
            raise FgDrakeError(f"checkpoint {checkpoint} was trained with {self.model.config.text_dim}-d text "
                               f"features, the configured encoder gives {features.dim}-d")
        self.features, self.knowledge, self.seed = features, knowledge, seed
        self.collator = Collator(features, KnownConcepts.from_dict(meta["known"]), self.model.config, images)

    def _texts(self, class_name: str, task: str, instruction: str) -> dict[str, str]:
        lengths = self.model.config.text_lengths
        texts = {"instruction": instruction}
        for key, kind, name, knowledge_kind, length, pooled in (
            ("object_semantic", "class", class_name, "semantic", lengths["object"], False),
            ("task_semantic", "task", task, "semantic", lengths["task"], False),
            ("object_geometric", "class", class_name, "geometric", lengths["geometric"], True),
            ("task_geometric", "task", task, "geometric", lengths["geometric"], True),
        ):
            texts[key] = self.knowledge.paragraphs(name, kind, knowledge_kind, 1, self.seed)[0]
            self.features.add([texts[key]], length, pooled=pooled)
        self.features.add([instruction], lengths["instruction"])
        self.features.add([class_name, task], NAME_LENGTH, pooled=True)
        return texts

    @torch.inference_mode()
    def score(self, points_O: np.ndarray, rgb: np.ndarray, X_OG: np.ndarray, class_name: str, task: str,
              instruction: str, sampler_scores: np.ndarray | None = None,
              colours: np.ndarray | None = None) -> np.ndarray:
        """Scores [G] of grasps X_OG [G, 4, 4] on the cloud points_O [N, 3] (m) with the crop rgb [H, W, 3];
        ``sampler_scores`` [G], the candidates' stability scores, are needed by a ``stability_prior`` model,
        and ``colours`` [N, 3] uint8, the points' colours, by a ``point_colour`` one."""
        points_O = np.asarray(points_O, dtype=np.float32)
        if points_O.ndim != 2 or points_O.shape[1] != 3 or len(points_O) == 0:
            raise FgDrakeError(f"object cloud must be a non-empty [N, 3] array, got shape {points_O.shape}")
        if len(X_OG) == 0:
            return np.zeros(0)
        if self.model.config.point_colour:
            points_O = with_colours(points_O, colours, "the object cloud given to the scorer")
        points = resample(points_O, self.model.config.num_points, np.random.default_rng(self.seed))
        item = {
            "points": points[:, :3],
            "colours": points[:, 3:],
            "image": np.ascontiguousarray(np.asarray(rgb, dtype=np.uint8).transpose(2, 0, 1)),
            "class_name": class_name,
            "task": task,
            **self._texts(class_name, task, instruction),
        }
        encoding = self.model.encode_object(self.collator.objects([item]).to(self.device))
        grasps = torch.from_numpy(np.asarray(X_OG, dtype=np.float32))[None].to(self.device)
        stability = None if sampler_scores is None else torch.as_tensor(
            np.asarray(sampler_scores, dtype=np.float32))[None].to(self.device)
        return torch.sigmoid(self.model.score_grasps(encoding, grasps, stability))[0].cpu().numpy()
