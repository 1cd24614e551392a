"""Pictures of a run's tallies: how many trials passed each stage, per setting (the runner's summary.png).

A stage a trial never reached counts as not passed (as in the tables of fg_drake/trials/tally.py), so the bars
of one setting can only fall from stage to stage; the last group is the overall success.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from fg_drake.errors import FgDrakeError
from fg_drake.trials.records import STAGES
from fg_drake.trials.tally import success_interval

SUCCESS = "success"


def _stages(summary_settings: dict) -> list[str]:
    """Stages any setting reached, in pipeline order (the record's STAGES first, then others as met)."""
    seen = [s for entry in summary_settings.values() for s in entry["stages"]]
    return [s for s in STAGES if s in seen] + list(dict.fromkeys(s for s in seen if s not in STAGES))


def plot_tally(summary_settings: dict, out_png: Path | str, title: str = "") -> Path:
    """Grouped bars, one group per stage (and success), one bar per setting: the fraction of the setting's
    trials that passed, labelled "passes/trials"; a stage a setting does not have (no grounding in a task-agnostic
    run) gets no bar; the success bar carries its 95 % Wilson interval, labelled above it. ``summary_settings``
    is ``tally(records)`` (summary.json's "settings")."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    if not summary_settings:
        raise FgDrakeError("plot_tally: the summary has no settings (no trial finished)")
    for setting, entry in summary_settings.items():
        missing = {"trials", "stages", "success"} - set(entry)
        if missing:
            raise FgDrakeError(f"plot_tally: setting '{setting}' lacks key '{min(missing)}' (expected tally() output)")
    groups = [*_stages(summary_settings), SUCCESS]
    settings = list(summary_settings)
    width = 0.8 / len(settings)
    x = np.arange(len(groups))
    figure, ax = plt.subplots(figsize=(max(5.0, 1.4 * len(groups) + 0.4 * len(settings)), 4.2))
    colors = plt.get_cmap("tab10")
    for k, setting in enumerate(settings):
        entry = summary_settings[setting]
        n = max(int(entry["trials"]), 1)
        passes = {g: int(entry["stages"][g]) for g in groups if g in entry["stages"]}
        passes[SUCCESS] = int(entry["success"])
        shown = [i for i, g in enumerate(groups) if g in passes]  # a stage the setting does not have: no bar
        offset = (k - (len(settings) - 1) / 2) * width
        bars = ax.bar(x[shown] + offset, [passes[groups[i]] / n for i in shown], width,
                      label=f"{setting} ({entry['trials']} trials)", color=colors(k % 10))
        labels = [f"{passes[groups[i]]}/{entry['trials']}" for i in shown]
        ax.bar_label(bars, labels[:-1] + [""], fontsize=7, padding=1)  # success: labelled above its interval
        low, high = success_interval(passes[SUCCESS], int(entry["trials"]))
        rate = passes[SUCCESS] / n
        ax.errorbar(x[-1] + offset, rate, yerr=[[rate - low], [high - rate]], color="black", capsize=2, lw=0.8)
        ax.annotate(labels[-1], (x[-1] + offset, high), xytext=(0, 2), textcoords="offset points", ha="center",
                    va="bottom", fontsize=7)
    ax.set_xticks(x, [g.capitalize() for g in groups])
    ax.set_ylim(0.0, 1.12)
    ax.set_ylabel("fraction of trials passed")
    ax.set_title(title or "passes per stage")
    ax.grid(axis="y", alpha=0.3)
    ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.1), ncol=min(len(settings), 3), frameon=False)
    figure.tight_layout()
    out_png = Path(out_png)
    out_png.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(out_png, dpi=110)
    plt.close(figure)
    return out_png
