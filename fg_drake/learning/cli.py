"""`fg-drake dataset build`, `fg-drake train`, `fg-drake evaluate` and `fg-drake calibrate`: build SimTaskGrasp,
train one method on one setting and fold, evaluate every run at once, read a checkpoint's reject threshold off
its validation pairs."""

from __future__ import annotations

import argparse
from dataclasses import replace
from pathlib import Path

from fg_drake.errors import FgDrakeError
from fg_drake.learning.baselines import LEARNED
from fg_drake.learning.dataset_format import GRASP_SETS, LABEL_KINDS
from fg_drake.learning.evaluator import ABLATIONS, PRESETS, preset
from fg_drake.learning.splits import NUM_FOLDS, PARTS, SETTINGS
from fg_drake.learning.text_features import TextFeatures

DEFAULT_DATASET = Path("data/simtaskgrasp")
DEFAULT_RUNS = Path("runs")

GRASPS_HELP = ("the grasps read: all (default) or stable, only those the labeller's close calls stable (TaskGrasp's "
               "protocol: its 25 grasps per instance are stable, so a label judges the task's parts alone; needs a "
               "dataset built with stable arrays)")


def _add_text_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--dataset", type=Path, default=DEFAULT_DATASET, help="SimTaskGrasp folder (index.json)")
    parser.add_argument("--encoder", default="minilm", help="text encoder: minilm (default), bert or clip")
    parser.add_argument("--encoder-path", type=Path, default=None, help="local weights for bert / clip")
    parser.add_argument("--knowledge", type=Path, default=None, help="knowledge base folder (default: shipped)")
    parser.add_argument("--text-cache", type=Path, default=None,
                        help="on-disk text (and image token) feature cache (default: RUNS/.text_cache; calibrate: "
                             "the user cache)")
    parser.add_argument("--image-encoder-path", type=Path, default=None,
                        help="local transformers CLIP folder: train reads its patch features as the geometric "
                             "branch's image tokens (image_source precomputed); evaluate and calibrate need it "
                             "for checkpoints trained so")
    parser.add_argument("--threads", type=int, default=None, help="torch intra-op threads")
    parser.add_argument("--device", default="cpu", help="torch device of the model (cpu, cuda, cuda:1 ...)")


def _register_dataset(subparsers: argparse._SubParsersAction) -> None:
    from fg_drake.learning.dataset_build import GRASP_CLOUDS, POSES, BuildConfig

    defaults = BuildConfig()
    dataset = subparsers.add_parser("dataset", help="SimTaskGrasp dataset tools")
    commands = dataset.add_subparsers(dest="dataset_command", required=True)
    build = commands.add_parser("build", help="render, sample and label catalog instances into a dataset")
    build.add_argument("--out", type=Path, required=True, help="dataset folder (created; a rerun resumes)")
    build.add_argument("--classes", nargs="+", default=None, help="catalog classes (default: all)")
    build.add_argument("--instances", type=int, default=None, help="instances per class (default: the catalog's)")
    build.add_argument("--views", type=int, default=defaults.views, help="rendered views per instance")
    build.add_argument("--render-size", type=int, nargs=2, default=(defaults.width, defaults.height),
                       metavar=("WIDTH", "HEIGHT"), help="pixels of each rendered view")
    build.add_argument("--crop", type=int, default=defaults.crop, help="side of the stored RGB crops (pixels)")
    build.add_argument("--fused-points", type=int, default=defaults.max_fused_points)
    build.add_argument("--partial-points", type=int, default=defaults.max_partial_points, help="per view")
    build.add_argument("--grasp-cloud", choices=GRASP_CLOUDS, default=defaults.grasp_cloud,
                       help="sample the grasps on the fused cloud, or on single views as a trial does")
    build.add_argument("--pose", choices=POSES, default=defaults.pose,
                       help="each instance upright as modelled, or in a resting pose drawn as a trial draws it")
    build.add_argument("--workers", type=int, default=2, help="parallel Ray workers (0: build in this process)")
    build.add_argument("--ray-address", default=None, help="HOST:PORT of a running Ray cluster to use instead")
    build.add_argument("--seed", type=int, default=defaults.seed, help="noise, sampler and split seed")
    build.set_defaults(func=_build_dataset)


def _build_dataset(args: argparse.Namespace) -> int:
    from fg_drake.learning.dataset_build import BuildConfig, build_dataset, catalog_jobs

    config = BuildConfig(views=args.views, width=args.render_size[0], height=args.render_size[1], crop=args.crop,
                         max_fused_points=args.fused_points, max_partial_points=args.partial_points,
                         grasp_cloud=args.grasp_cloud, pose=args.pose, seed=args.seed)
    jobs = catalog_jobs(args.classes, args.instances)
    report = build_dataset(args.out, jobs, config, args.workers, args.ray_address)
    times = list(report.built.values())
    per = f", {sum(times) / len(times):.2f} s per instance (worker time)" if times else ""
    print(f"{args.out}: {len(report.built)} built{per}, {len(report.skipped)} already valid, "
          f"{len(report.corrupt)} corrupt rebuilt; {report.wall_seconds:.1f} s wall")
    if report.splits_note:
        print(f"splits.json not written: {report.splits_note}")
    return 0


def register(subparsers: argparse._SubParsersAction) -> None:
    _register_dataset(subparsers)
    train = subparsers.add_parser("train", help="train the evaluator or a baseline on one setting and fold")
    train.add_argument("--method", choices=LEARNED, default="foundationgrasp")
    train.add_argument("--setting", choices=SETTINGS, required=True)
    train.add_argument("--fold", type=int, choices=range(NUM_FOLDS), required=True)
    train.add_argument("--config", choices=sorted(PRESETS), default="fast", help="evaluator size preset")
    train.add_argument("--ablation", action="append", choices=sorted(ABLATIONS), default=[],
                       help="switch off a part or change the fusion (repeatable); the run label gets it")
    train.add_argument("--epochs", type=int, default=None, help="epochs (default 50)")
    train.add_argument("--max-samples", type=int, default=None, help="samples per epoch at most (budget)")
    train.add_argument("--points", type=int, default=None, help="object points per item (default: preset's)")
    train.add_argument("--grasp-patch", type=int, default=None,
                       help="object points nearest the pads encoded per grasp (default: preset's; 0 = off; "
                            "the run label gets it)")
    train.add_argument("--stability-prior", action="store_true",
                       help="the head also reads the sampler's stability score (the run label gets it)")
    train.add_argument("--point-colour", action="store_true",
                       help="PointNet++ and the grasp patch read each point's RGB, as TaskGrasp's XYZRGB clouds give "
                            "it (needs a dataset built with point colours; the run label gets it)")
    train.add_argument("--colour-shuffle", action="store_true",
                       help="with --point-colour: each item's colour channels in a random order and its brightness "
                            "scaled, so that only where colours change is learnt (the run label gets it)")
    train.add_argument("--mirror", type=float, default=0.0,
                       help="chance per item of reflecting cloud and grasps (augmentation; default 0)")
    train.add_argument("--batch-size", type=int, default=None)
    train.add_argument("--lr", type=float, default=None, help="Adam learning rate (default 1e-4, the paper's)")
    train.add_argument("--item", choices=("grasp", "pair"), default="grasp",
                       help="grasp: one labelled grasp per item (the paper); pair: all labelled grasps of an "
                            "(instance, task) pair against one object encoding (~20x the labels per CPU second)")
    train.add_argument("--rank-weight", type=float, default=0.0,
                       help="weight of the within-pair ranking term (pair items; 0: off)")
    train.add_argument("--labels", choices=LABEL_KINDS, default="positive",
                       help="grasp labels to train on: positive (stable by the labeller's close and on the task's "
                       "parts, the default) or parts (on the task's parts, however stable the close)")
    train.add_argument("--grasps", choices=GRASP_SETS, default="all", help=GRASPS_HELP)
    train.add_argument("--workers", type=int, default=0, help="DataLoader worker processes")
    train.add_argument("--seed", type=int, default=0)
    train.add_argument("--out", type=Path, default=DEFAULT_RUNS, help="runs folder")
    train.add_argument("--resume", action="store_true", help="continue from the run's last.pt")
    _add_text_arguments(train)
    train.set_defaults(func=_train)

    evaluate = subparsers.add_parser("evaluate", help="mAP tables and plots of every run (and TAG)")
    evaluate.add_argument("--runs", type=Path, default=DEFAULT_RUNS, help="runs folder written by train")
    evaluate.add_argument("--settings", nargs="+", choices=SETTINGS, default=list(SETTINGS))
    evaluate.add_argument("--folds", nargs="+", type=int, choices=range(NUM_FOLDS), default=list(range(NUM_FOLDS)))
    evaluate.add_argument("--methods", nargs="+", default=None, help="run labels to include (default: all)")
    evaluate.add_argument("--part", choices=PARTS, default="test",
                          help="the split part scored: test (default), val (what picked the epochs) or train")
    evaluate.add_argument("--labels", choices=LABEL_KINDS, default="positive",
                          help="grasp labels the scores are ranked against (see train --labels)")
    evaluate.add_argument("--grasps", choices=GRASP_SETS, default="all", help=GRASPS_HELP)
    evaluate.add_argument("--oracle", action="store_true",
                          help="add the part-knowledge ceiling (row oracle_parts): grasps on the task's parts first, "
                               "each group in the sampler's order")
    evaluate.add_argument("--out", type=Path, default=None, help="output folder (default: RUNS/evaluation)")
    _add_text_arguments(evaluate)
    evaluate.set_defaults(func=_evaluate)

    calibrate = subparsers.add_parser("calibrate", help="a checkpoint's reject threshold from its validation pairs")
    calibrate.add_argument("checkpoint", type=Path, help="a trained checkpoint (best.pt or a shipped one)")
    calibrate.add_argument("--keep", type=float, default=0.9, help="share of compatible pairs the threshold keeps")
    calibrate.add_argument("--max-incompatible", type=int, default=1000, help="incompatible pairs scored at most")
    calibrate.add_argument("--out", type=Path, default=None,
                           help="JSON file for the table (default: CHECKPOINT's <name>.calibration.json)")
    _add_text_arguments(calibrate)
    calibrate.set_defaults(func=_calibrate)


def _encoder_setup(args: argparse.Namespace, default_cache: Path):
    import torch

    from fg_drake.knowledge.base import KnowledgeBase
    from fg_drake.knowledge.encoders import EncodingCache, encoder_from_config
    from fg_drake.knowledge.templates import random_instruction

    if args.threads:
        torch.set_num_threads(args.threads)
    encoder = encoder_from_config(args.encoder, args.encoder_path)
    cache = EncodingCache(args.text_cache or default_cache)
    images = None
    if args.image_encoder_path is not None:
        from fg_drake.knowledge.encoders import ClipEncoder
        from fg_drake.learning.image_features import ImageFeatures

        images = ImageFeatures(ClipEncoder(args.image_encoder_path), cache)
    return TextFeatures(encoder, cache), KnowledgeBase(args.knowledge), random_instruction, images


def _train(args: argparse.Namespace) -> int:
    from fg_drake.learning.evaluate import run_dir
    from fg_drake.learning.train import TrainConfig, Trainer

    overrides: dict[str, object] = {} if args.points is None else {"num_points": args.points}
    variants = list(args.ablation)
    if args.grasp_patch is not None:
        overrides["grasp_patch"] = args.grasp_patch
        variants.append(f"patch{args.grasp_patch}")
    if args.stability_prior:
        overrides["stability_prior"] = True
        variants.append("stability")
    if args.point_colour:
        overrides["point_colour"] = True
        variants.append("rgb")
    if args.colour_shuffle:
        if not args.point_colour:
            raise FgDrakeError("--colour-shuffle shuffles the point colours: it needs --point-colour")
        variants.append("shuffle")
    if not 0.0 <= args.mirror <= 1.0:
        raise FgDrakeError(f"--mirror {args.mirror:g} is a chance: it must lie in [0, 1]")
    if args.mirror:
        variants.append(f"mirror{args.mirror:g}")
    if args.rank_weight:
        variants.append(f"rank{args.rank_weight:g}")
    if args.labels != "positive":
        variants.append(args.labels)
    if args.grasps != "all":
        variants.append(f"{args.grasps}grasps")
    if args.image_encoder_path is not None:
        overrides["image_source"] = "precomputed"
        variants.append("clipimg")
    config = preset(args.config, tuple(args.ablation), **overrides)
    train_config = TrainConfig(seed=args.seed, num_workers=args.workers, max_samples_per_epoch=args.max_samples,
                               item=args.item, rank_weight=args.rank_weight, labels=args.labels,
                               grasps=args.grasps)
    if args.epochs is not None:
        train_config = replace(train_config, epochs=args.epochs)
    if args.batch_size is not None:
        train_config = replace(train_config, batch_size=args.batch_size)
    if args.lr is not None:
        train_config = replace(train_config, lr=args.lr)
    train_config = replace(train_config, augment=replace(train_config.augment, colour_shuffle=args.colour_shuffle,
                                                         mirror=args.mirror))
    label = "+".join([args.method, *([] if args.config == "fast" else [args.config]), *variants])
    features, knowledge, instruction, images = _encoder_setup(args, args.out / ".text_cache")
    trainer = Trainer(args.method, label, args.setting, args.fold, args.dataset,
                      run_dir(args.out, label, args.setting, args.fold), config, train_config, features,
                      knowledge, instruction, device=args.device, images=images)
    if args.resume and trainer.resume():
        print(f"resuming {label} {args.setting} fold {args.fold} after epoch {trainer.epoch}")
    result = trainer.run()
    last = result.history[-1] if result.history else {}
    print(f"best checkpoint: {result.best}  last epoch: {last}")
    return 0


def _evaluate(args: argparse.Namespace) -> int:
    from fg_drake.learning.evaluate import evaluate_all

    features, knowledge, instruction, images = _encoder_setup(args, args.runs / ".text_cache")
    out = args.out or args.runs / "evaluation"
    evaluate_all(args.dataset, args.runs, out, features, knowledge, instruction, tuple(args.settings),
                 tuple(args.folds), args.methods, device=args.device, part=args.part, grasp_labels=args.labels,
                 grasp_set=args.grasps, oracle=args.oracle, images=images)
    print(f"results, map.png and precision-recall plots in {out}")
    return 0


def _calibrate(args: argparse.Namespace) -> int:
    from fg_drake.learning.calibration import (
        calibrate,
        calibration_path,
        print_calibration,
        write_calibration,
    )
    from fg_drake.paths import user_cache_dir

    features, knowledge, instruction, images = _encoder_setup(args, user_cache_dir() / "text")
    calibration = calibrate(args.checkpoint, args.dataset, features, knowledge, instruction, args.keep,
                            max_incompatible=args.max_incompatible, device=args.device, images=images)
    print_calibration(calibration)
    out = args.out or calibration_path(args.checkpoint)
    write_calibration(calibration, out)
    print(f"table in {out}")
    return 0
