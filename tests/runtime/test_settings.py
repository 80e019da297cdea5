"""RuntimeSettings: validation names the field, the JSON form round-trips exactly."""

from __future__ import annotations

import json

import pytest

from compskill.runtime.safety import SafetyLimits
from compskill.runtime.settings import RuntimeSettings


def test_the_json_form_round_trips_exactly():
    limits = SafetyLimits([-0.1, -1e300], [0.3, 0.7], [5.0, 7.0], {"q1": (-1 / 3, 2 / 3)})
    s = RuntimeSettings(0.001, 5.0, (0.0, 1 / 3), ("swing",), {"start": 0.9}, limits)
    back = RuntimeSettings.from_dict(json.loads(json.dumps(s.to_dict())))
    assert back.to_dict() == s.to_dict()
    assert back.continue_motion == ("swing",) and back.idle_control == (0.0, 1 / 3)
    assert back.safety.state_bounds == {"q1": (-1 / 3, 2 / 3)}
    assert back.reset_options == {"start": 0.9}
    plain = RuntimeSettings()
    assert RuntimeSettings.from_dict(plain.to_dict()) == plain
    assert set(plain.to_dict()) == set(RuntimeSettings.__dataclass_fields__)


def test_settings_left_none_leave_the_tasks_own_in_force():
    import dataclasses

    from tests.learning import toy

    from compskill.learning.skill import build_executor
    from compskill.learning.tasks import register_task

    register_task(
        dataclasses.replace(
            toy.TASK, name="reach-idle", idle_control=(0.25,), reset_options={"start": 0.5}
        )
    )
    plain = RuntimeSettings(decision_period=0.02)
    assert set(plain.executor_kwargs()) == {"decision_period", "max_seconds", "continue_motion"}
    ex = build_executor("reach-idle", toy.skill().net, {}, **plain.executor_kwargs())
    assert ex.idle_control.tolist() == [0.25] and ex.reset_options == {"start": 0.5}
    own = RuntimeSettings(0.02, idle_control=(0.0,), reset_options={})
    ex = build_executor("reach-idle", toy.skill().net, {}, **own.executor_kwargs())
    assert ex.idle_control.tolist() == [0.0] and ex.reset_options == {}


@pytest.mark.parametrize(
    "kwargs, error, match",
    [
        ({"decision_period": 0.0}, ValueError, "decision_period"),
        ({"max_seconds": -1.0}, ValueError, "max_seconds"),
        ({"idle_control": [[0.0]]}, ValueError, "idle_control"),
        ({"continue_motion": "swing"}, TypeError, "continue_motion"),
        ({"continue_motion": [1]}, TypeError, "continue_motion"),
        ({"reset_options": [("start", 1)]}, TypeError, "reset_options"),
        ({"safety": {"control_low": [0.0]}}, TypeError, "safety"),
    ],
)
def test_bad_settings_name_the_field(kwargs, error, match):
    with pytest.raises(error, match=match):
        RuntimeSettings(**kwargs)


def test_from_dict_names_unknown_and_missing_keys():
    data = {**RuntimeSettings().to_dict(), "decision_periode": 0.01}
    del data["max_seconds"]
    match = r"unknown \['decision_periode'\].*missing \['max_seconds'\]"
    with pytest.raises(ValueError, match=match):
        RuntimeSettings.from_dict(data)
