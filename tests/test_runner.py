"""Records survive a killed run: a torn last line is dropped, finished trials are neither lost nor repeated."""

import argparse
import json

import pytest

from fg_drake.cli import main
from fg_drake.errors import FgDrakeError
from fg_drake.paths import scenarios_dir
from fg_drake.scenario import Scenario
from fg_drake.trials.cli import parse_trial_ids
from fg_drake.trials.records import StageOutcome, TrialRecord, append_record, read_records
from fg_drake.trials.runner import _resume, check_same_scenario, input_fingerprints
from fg_drake.trials.tog_config import TogConfig


def _record(trial: int) -> TrialRecord:
    record = TrialRecord(scenario="s.yaml", seed=1, trial=trial)
    record.stages["perception"] = StageOutcome(True)
    record.stages["action"] = StageOutcome(False, "object dropped during the hold")
    return record


def test_torn_last_line_is_dropped(tmp_path):
    path = tmp_path / "trials.jsonl"
    append_record(path, _record(0))
    append_record(path, _record(1))
    with path.open("a") as stream:
        stream.write('{"scenario": "s.yaml", "seed"')  # killed mid-write
    records = _resume(path)
    assert [r.trial for r in records] == [0, 1]
    assert len(path.read_text().splitlines()) == 2  # the torn tail is gone before new lines are appended
    assert read_records(path)[1].stages["action"].reason == "object dropped during the hold"
    assert not records[1].success and records[1].failed_stage == "action"


def test_rerun_resumes_without_repeating(tmp_path):
    scenario = str(scenarios_dir() / "quickstart.yaml")
    assert main(["run", scenario, "--trials", "1", "--out", str(tmp_path)]) == 0
    first = (tmp_path / "trials.jsonl").read_text().splitlines()
    assert main(["run", scenario, "--trials", "2", "--out", str(tmp_path)]) == 0
    lines = (tmp_path / "trials.jsonl").read_text().splitlines()
    assert lines[0] == first[0]
    assert sorted(json.loads(line)["trial"] for line in lines) == [0, 1]
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["settings"]["task_agnostic"]["trials"] == 2


def test_only_runs_the_named_trials_as_the_whole_run_draws_them(tmp_path, capsys):
    scenario = str(scenarios_dir() / "quickstart.yaml")
    assert main(["run", scenario, "--trials", "2", "--out", str(tmp_path / "whole")]) == 0
    assert main(["run", scenario, "--trials", "2", "--only", "1", "--out", str(tmp_path / "one")]) == 0
    whole, one = (read_records(tmp_path / name / "trials.jsonl") for name in ("whole", "one"))
    assert [r.trial for r in one] == [1]
    def outcome(r: TrialRecord) -> tuple:
        return r.object_class, r.object_instance, r.chosen_grasp, {k: (v.passed, v.reason) for k, v in r.stages.items()}

    assert outcome(one[0]) == outcome(whole[1])
    assert main(["run", scenario, "--trials", "2", "--only", "1,2", "--out", str(tmp_path / "beyond")]) == 2
    assert "--only: trial 2 is not below the trial count 2" in capsys.readouterr().err
    assert not (tmp_path / "beyond" / "trials.jsonl").exists()


@pytest.mark.parametrize("text,ids", [("3", [3]), ("5,1,1", [1, 5]), ("2-4,9", [2, 3, 4, 9])])
def test_trial_ids_parse(text, ids):
    assert parse_trial_ids(text) == ids


@pytest.mark.parametrize("text", ["", "a", "4-2", "1,,2", "-3"])
def test_bad_trial_ids_are_named(text):
    with pytest.raises(argparse.ArgumentTypeError, match=f"in '{text}'"):
        parse_trial_ids(text)


def test_a_folder_resumes_only_the_scenario_its_trials_ran(tmp_path, capsys):
    scenario = str(scenarios_dir() / "quickstart.yaml")
    assert main(["run", scenario, "--trials", "1", "--out", str(tmp_path)]) == 0
    assert main(["run", scenario, "--trials", "1", "--set", "random_seed=5", "--out", str(tmp_path)]) == 2
    error = capsys.readouterr().err
    assert f"{tmp_path / 'scenario.yaml'}: the trials in {tmp_path} ran another scenario (random_seed:" in error
    assert main(["run", scenario, "--trials", "1", "--set", "sampler.friction=0.3", "--out", str(tmp_path)]) == 2
    assert len((tmp_path / "trials.jsonl").read_text().splitlines()) == 1  # nothing mixed in, nothing lost


def test_method_override_needs_a_tog_scenario(tmp_path, capsys):
    scenario = str(scenarios_dir() / "quickstart.yaml")
    assert main(["run", scenario, "--method", "tag", "--out", str(tmp_path)]) == 2
    assert "need a scenario with a tog section" in capsys.readouterr().err
    assert not (tmp_path / "trials.jsonl").exists()


def test_a_folder_resumes_only_with_the_checkpoint_its_trials_read(tmp_path):
    """The scenario names its checkpoint; a file replaced under that name is another model, and must not mix in."""
    checkpoint = tmp_path / "model.pt"
    checkpoint.write_bytes(b"first weights")
    scenario = Scenario()
    scenario.source_path = str(tmp_path / "tog.yaml")
    scenario.tog = TogConfig(checkpoint=str(checkpoint))
    out = tmp_path / "run"
    out.mkdir()
    check_same_scenario(out, scenario, finished=False)
    check_same_scenario(out, scenario, finished=True)  # the same file: it resumes
    checkpoint.write_bytes(b"other weights")
    with pytest.raises(FgDrakeError, match=rf"{checkpoint} \(tog.checkpoint\): the file changed since the trials in "
                                           rf"{out} ran"):
        check_same_scenario(out, scenario, finished=True)
    check_same_scenario(out, scenario, finished=False)  # a run with no finished trials records the new file
    check_same_scenario(out, scenario, finished=True)
    tag = Scenario()
    tag.source_path = scenario.source_path
    tag.tog = TogConfig(method="tag", classes_from="list", classes=["mug"], tasks_from="list", tasks=["pour"])
    assert input_fingerprints(tag) == {}  # TAG on listed classes reads no checkpoint
