import json

import pytest

from compskill.learning.config import (
    CreditConfig,
    LearnerConfig,
    PolicyConfig,
    PracticeConfig,
)


def test_flat_and_nested_dicts_build_the_same_config():
    flat = {
        "max_trials": 12,
        "demo_lr": 0.2,
        "credit": "style",  # flat: how to credit; nested: the credit part
        "explore": ["drive"],
        "stride": 10,
        "seed": 3,
    }
    nested = {
        "practice": {"max_trials": 12},
        "credit": {"lr": 0.2},
        "exploration": {"policies": ["drive"]},
        "policies": {"sample_period": 0.01},
        "seed": 3,
    }
    a, b = LearnerConfig.from_dict(flat), LearnerConfig.from_dict(nested)
    assert a == b
    assert a.exploration.policies == ("drive",) and a.credit == CreditConfig(lr=0.2)
    # the nested dict round-trips through JSON (config.json) exactly
    assert LearnerConfig.from_dict(json.loads(json.dumps(a.to_dict()))) == a


def test_the_styles_weights_are_searched_by_default_but_not_in_a_run_saved_before():
    assert LearnerConfig().credit.search is True and LearnerConfig().critic.net_verdict is True
    # a run folder's config.json written before credit.search existed resumes as it began
    for saved in ({"practice": {"max_trials": 12}, "credit": {"lr": 0.2}}, {"max_trials": 12}):
        cfg = LearnerConfig.from_saved(saved)
        assert cfg.credit.search is False and cfg.practice.max_trials == 12
        assert cfg.critic.net_verdict is False and cfg.practice.refit == "batch"
    # a setting the saved dict names, flat or nested, is kept
    assert LearnerConfig.from_saved({"refit": "window"}).practice.refit == "window"
    assert LearnerConfig.from_saved({"critic": {"net_verdict": True}}).critic.net_verdict
    old_flat = LearnerConfig.from_saved({"credit": "demo", "demo_lr": 0.2})
    assert old_flat.credit == CreditConfig(by="demo", lr=0.2, search=False)
    # what a run saves now comes back exactly, whichever the setting
    for search in (True, False):
        cfg = LearnerConfig().replace(
            {"credit": {"search": search}, "critic": {"net_verdict": not search}}
        )
        assert LearnerConfig.from_saved(json.loads(json.dumps(cfg.to_dict()))) == cfg
    with pytest.raises(TypeError, match="settings"):
        LearnerConfig.from_saved([("credit", {})])


def test_replace_keeps_what_it_does_not_name():
    base = LearnerConfig(practice=PracticeConfig(window=30, target=0.95))
    cfg = base.replace({"practice": {"max_trials": 7}}, seed=2)
    assert (cfg.practice.window, cfg.practice.max_trials, cfg.seed) == (30, 7, 2)
    assert base.practice.max_trials == 150 and base.seed == 0


def test_unknown_settings_name_the_key_and_the_allowed_ones():
    with pytest.raises(ValueError, match=r"practice\.max_trail: unknown setting; practice has "):
        LearnerConfig.from_dict({"practice": {"max_trail": 3}})
    with pytest.raises(ValueError, match=r"colour: unknown setting; expected one of adaptation"):
        LearnerConfig.from_dict({"colour": 1})
    with pytest.raises(TypeError, match="practice: expected a mapping"):
        LearnerConfig.from_dict({"practice": 3})
    with pytest.raises(TypeError, match="policies: expected a PolicyConfig"):
        LearnerConfig(policies={"n_subset": 3})
    with pytest.raises(AttributeError):
        LearnerConfig().learn_conditions = False  # a flat name is not an attribute


def test_sample_period_is_seconds_scaled_by_the_data_rate():
    cfg = PolicyConfig()  # 0.01 s
    assert cfg.stride(0.001) == 10  # 1 kHz: every 10th step, as before
    assert cfg.stride(0.05) == 1  # 20 Hz: every step
    assert PolicyConfig(sample_period=0.1).stride(0.05) == 2
    with pytest.raises(ValueError, match="sample_period"):
        PolicyConfig(sample_period=0.0)
    with pytest.raises(ValueError, match="stride"):
        LearnerConfig.from_dict({"stride": 0})


def test_load_config_reads_yaml_and_names_the_file_in_errors(tmp_path):
    from compskill.learning.config import load_config

    path = tmp_path / "learner.yaml"
    path.write_text("practice:\n  max_trials: 5\nexplore: [drive]\n")
    cfg = load_config(path)
    assert cfg.practice.max_trials == 5 and cfg.exploration.policies == ("drive",)
    path.write_text("")
    assert load_config(path, base=cfg) == cfg
    path.write_text("- 1\n- 2\n")
    with pytest.raises(ValueError, match=r"learner\.yaml: expected a mapping of settings"):
        load_config(path)
    path.write_text("critic: {refit: 1}\n")
    with pytest.raises(ValueError, match=r"learner\.yaml: critic\.refit: expected a bool"):
        load_config(path)
    with pytest.raises(FileNotFoundError, match="no such learner config file"):
        load_config(tmp_path / "missing.yaml")


def test_every_bad_setting_is_named_by_its_nested_path():
    import dataclasses

    from compskill.learning import config as config_module

    for part, cls in config_module._PARTS.items():
        for f in dataclasses.fields(cls):
            with pytest.raises((TypeError, ValueError)) as err:
                LearnerConfig.from_dict({part: {f.name: -7.5}})
            assert str(err.value).startswith(f"{part}.{f.name}"), (part, f.name, err.value)
