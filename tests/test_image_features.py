"""Precomputed CLIP image tokens: the patch features of a local CLIP, encoded once per crop, trained on, and
required again (the same CLIP) wherever the checkpoint scores: evaluation, calibration and the robot's scorer."""

from dataclasses import replace

import numpy as np
import pytest
import torch
from learning_doubles import FixedKnowledge, HashingEncoder, instruction, tiny_config, write_synthetic_dataset
from tiny_clip import write_tiny_clip

from fg_drake.errors import FgDrakeError
from fg_drake.knowledge.encoders import ClipEncoder, EncodingCache
from fg_drake.learning.calibration import calibrate
from fg_drake.learning.dataset_format import read_index, read_shard
from fg_drake.learning.evaluate import evaluate_all, run_dir
from fg_drake.learning.image_features import ImageFeatures
from fg_drake.learning.samples import AugmentConfig
from fg_drake.learning.scoring import TaskGraspScorer
from fg_drake.learning.text_features import TextFeatures
from fg_drake.learning.train import TrainConfig, Trainer

TRAIN = TrainConfig(epochs=1, batch_size=8, lr=3e-3, max_samples_per_epoch=24, max_val_pairs=4,
                    paragraphs_per_name=2, instructions_per_pair=2, augment=AugmentConfig(partial_prob=0.5))


@pytest.fixture(scope="module")
def clip(tmp_path_factory):
    return ClipEncoder(write_tiny_clip(tmp_path_factory.mktemp("tiny_clip")))


@pytest.fixture(scope="module")
def dataset(tmp_path_factory):
    return write_synthetic_dataset(tmp_path_factory.mktemp("simtaskgrasp"))


class CountingClip:
    """The tiny CLIP, counting the crops it encodes."""

    def __init__(self, clip: ClipEncoder) -> None:
        self.clip, self.identity, self.image_token_dim, self.crops = clip, clip.identity, clip.image_token_dim, 0

    def encode_image_tokens(self, images: torch.Tensor, grid: int) -> torch.Tensor:
        self.crops += len(images)
        return self.clip.encode_image_tokens(images, grid)


def crops(count: int, seed: int = 0) -> list[np.ndarray]:
    return list(np.random.default_rng(seed).integers(0, 255, (count, 3, 16, 16), dtype=np.uint8))


def test_patch_tokens_are_the_vision_towers_last_layer_pooled_to_the_grid(clip):
    images = torch.rand(2, 3, 30, 30)  # the tiny CLIP's side: 3 x 3 patches of 10 px
    with torch.inference_mode():
        patches = clip.model.vision_model(pixel_values=clip._pixels(images)).last_hidden_state[:, 1:]
    torch.testing.assert_close(clip.encode_image_tokens(images, 3), patches)  # its own grid: the patches
    pooled = clip.encode_image_tokens(images, 1)
    assert pooled.shape == (2, 1, clip.image_token_dim) == (2, 1, 32)
    torch.testing.assert_close(pooled[:, 0], patches.mean(dim=1), rtol=1e-4, atol=1e-5)


def test_each_crop_is_encoded_once_and_a_second_run_reads_the_disk_cache(clip, tmp_path):
    counting = CountingClip(clip)
    features = ImageFeatures(counting, EncodingCache(tmp_path))
    batch = crops(5)
    tokens = features.batch(batch + batch[:2], grid=2)
    assert tokens.shape == (7, 4, 32) and counting.crops == 5
    torch.testing.assert_close(tokens[5:], tokens[:2])
    assert not torch.allclose(tokens[0], tokens[1])
    again = CountingClip(clip)
    torch.testing.assert_close(ImageFeatures(again, EncodingCache(tmp_path)).batch(batch, grid=2), tokens[:5],
                               rtol=1e-3, atol=1e-3)  # float16 in memory
    assert again.crops == 0
    features.batch(batch[:1], grid=3)  # another grid is another token set
    assert counting.crops == 6


def test_a_checkpoint_trained_on_clip_tokens_scores_only_with_that_clip(clip, dataset, tmp_path):
    features = TextFeatures(HashingEncoder())
    config = replace(tiny_config("fast"), image_source="precomputed")
    with pytest.raises(FgDrakeError, match="image tokens"):
        Trainer("foundationgrasp", "clipimg", "instance", 0, dataset, tmp_path / "x", config, TRAIN, features,
                FixedKnowledge(), instruction)
    images = ImageFeatures(clip)
    runs = tmp_path / "runs"
    trainer = Trainer("foundationgrasp", "clipimg", "instance", 0, dataset, run_dir(runs, "clipimg", "instance", 0),
                      config, TRAIN, features, FixedKnowledge(), instruction, images=images)
    assert trainer.config.image_token_dim == 32
    assert trainer.model.geometry.branch.image.project.in_features == 32
    best = trainer.run(progress=False).best

    summary = evaluate_all(dataset, runs, tmp_path / "eval", features, FixedKnowledge(), instruction,
                           settings=("instance",), folds=(0,), images=images)["summary"]
    assert 0.0 <= summary["clipimg"]["instance"]["instance"]["mean"] <= 1.0
    with pytest.raises(FgDrakeError, match=f"{best}.*reads the image tokens of the CLIP '{clip.identity}'"):
        evaluate_all(dataset, runs, tmp_path / "eval", features, FixedKnowledge(), instruction,
                     settings=("instance",), folds=(0,))
    with pytest.raises(FgDrakeError, match="image tokens"):
        calibrate(best, dataset, features, FixedKnowledge(), instruction)
    (tmp_path / "other_clip").mkdir()
    other = ClipEncoder(write_tiny_clip(tmp_path / "other_clip", layers=1))
    with pytest.raises(FgDrakeError, match="the configured one is"):
        TaskGraspScorer(best, features, FixedKnowledge(), images=ImageFeatures(other))

    scorer = TaskGraspScorer(best, features, FixedKnowledge(), images=images)
    shard = read_shard(dataset, read_index(dataset).instances[0])
    args = (shard.fused_cloud, shard.rgb[0], shard.X_OG, shard.class_name, "pour", "pour with the mug")
    scores = scorer.score(*args)
    assert scores.shape == (len(shard.X_OG),) and ((scores >= 0) & (scores <= 1)).all()
    np.testing.assert_allclose(scorer.score(*args), scores)

    from fg_drake.trials.tog import _resources

    with pytest.raises(FgDrakeError, match="tog.clip_path"):  # a scenario must name the CLIP as well
        _resources("foundationgrasp", best, tmp_path / "text", "", "")
