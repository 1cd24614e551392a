"""The reject-threshold calibration: the chosen threshold keeps the share of compatible pairs asked for, read
off a trained checkpoint's validation pairs in the real on-disk format."""

from itertools import pairwise

import numpy as np
import pytest
from learning_doubles import FixedKnowledge, HashingEncoder, instruction, tiny_config, write_synthetic_dataset

from fg_drake.errors import FgDrakeError
from fg_drake.learning.calibration import (
    calibrate,
    calibrated_threshold,
    calibration_path,
    choose_threshold,
    rejection_rates,
    write_calibration,
)
from fg_drake.learning.evaluate import run_dir
from fg_drake.learning.text_features import TextFeatures
from fg_drake.learning.train import TrainConfig, Trainer


def test_the_threshold_keeps_the_asked_share_of_compatible_pairs():
    best = np.array([0.1, 0.2, 0.3, 0.4, 0.9, 0.05])
    compatible = np.array([True, True, True, True, False, False])
    threshold = choose_threshold(best, compatible, keep=0.75)
    assert threshold == 0.2
    assert rejection_rates(best, compatible, threshold) == {
        "threshold": 0.2, "compatible_kept": 0.75, "incompatible_rejected": 0.5}
    assert choose_threshold(best, compatible, keep=1.0) == 0.1  # keep all: the lowest compatible best score
    with pytest.raises(FgDrakeError, match="keep: the share of compatible pairs to keep must be in"):
        choose_threshold(best, compatible, keep=0.0)
    with pytest.raises(FgDrakeError, match="at least one compatible"):
        choose_threshold(best, np.zeros(6, dtype=bool), keep=0.9)


def test_calibrating_a_checkpoint_on_its_validation_pairs(tmp_path):
    dataset = write_synthetic_dataset(tmp_path / "data")
    features = TextFeatures(HashingEncoder())
    train = TrainConfig(epochs=1, batch_size=8, max_samples_per_epoch=16, max_val_pairs=2,
                        paragraphs_per_name=2, instructions_per_pair=2)
    best = Trainer("foundationgrasp", "foundationgrasp", "instance", 0, dataset,
                   run_dir(tmp_path / "runs", "foundationgrasp", "instance", 0), tiny_config(), train, features,
                   FixedKnowledge(), instruction).run(progress=False).best
    calibration = calibrate(best, dataset, features, FixedKnowledge(), instruction, keep=0.5)
    assert (calibration.setting, calibration.fold, calibration.part) == ("instance", 0, "val")
    assert calibration.compatible_pairs > 0
    rows = calibration.rows
    assert [r["threshold"] for r in rows] == sorted(r["threshold"] for r in rows)
    chosen = next(r for r in rows if r["threshold"] == calibration.threshold)
    assert chosen["compatible_kept"] >= 0.5
    kept = [r["compatible_kept"] for r in rows]
    assert all(a >= b for a, b in pairwise(kept))  # a higher threshold never keeps more

    with pytest.raises(FgDrakeError, match="no calibration best.calibration.json beside it"):
        calibrated_threshold(best)
    write_calibration(calibration, calibration_path(best))
    assert calibrated_threshold(best) == calibration.threshold
    with best.open("ab") as handle:  # a retrained file under the same name
        handle.write(b"\0")
    with pytest.raises(FgDrakeError, match="calibrated for another version of best.pt"):
        calibrated_threshold(best)
