"""Practice that moves reactive policies: the correction, its search and the versions."""

from __future__ import annotations

import json

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from compskill.evaluation import Evaluation
from compskill.gp import GPPolicy
from compskill.learning.learner import Learner, LearnerConfig
from compskill.learning.policy_search import ResidualSearch
from compskill.runtime.policy import ResidualReactivePolicy

from . import toy


def _gp(seed=0):
    rng = np.random.default_rng(seed)
    X = rng.normal(size=(30, 2))
    y = np.sin(X[:, :1]) + 0.1 * X[:, 1:]
    return GPPolicy(random_state=0, n_restarts=0).fit(X, y)


def _search(scale=0.5, gain=0.2, seed=1):
    return ResidualSearch.create(_gp(), 1, scale, gain, np.random.default_rng(seed))


def _policy(search, tries=None):
    gp = _gp()
    return ResidualReactivePolicy(gp.compile(), 1, **search.residual(), tries=tries)


def test_a_zero_correction_runs_the_gp_and_a_learned_one_adds_gain_and_features():
    search = _search()
    pol = _policy(search)
    x = np.array([0.3, -0.2])
    f = _gp().compile()(x).copy()
    np.testing.assert_allclose(pol(x, 0.0), f, rtol=1e-12)
    search.g[:] = 0.5
    search.C[:] = np.random.default_rng(3).normal(size=search.C.shape)
    pol = _policy(search)
    phi = np.cos(((x - search.x_mean) / search.denom) @ search.W + search.b)
    np.testing.assert_allclose(pol(x, 0.0), 1.5 * f + phi @ search.C, rtol=1e-10)


def test_a_trials_seed_chooses_its_explored_weights():
    search = _search()
    search.draw(0, 111, True, np.random.default_rng(5))
    search.draw(1, 222, False, np.random.default_rng(5))
    pol = _policy(search, tries=search.seeds([0, 1]))
    assert set(pol.tries) == {111}  # a trial of the mean runs the learned weights
    x = np.array([0.1, 0.4])
    pol.choose(222)
    mean = pol(x, 0.0).copy()
    assert pol.explored == 0.0
    pol.choose(111)
    assert pol.explored == 1.0 and not np.allclose(pol(x, 0.0), mean)


def test_the_correction_is_validated():
    s = _search().residual()
    gp = _gp()
    with pytest.raises(ValueError, match="denom"):
        ResidualReactivePolicy(gp.compile(), 1, **{**s, "denom": -s["denom"]})
    with pytest.raises(ValueError, match="W"):
        ResidualReactivePolicy(gp.compile(), 1, **{**s, "W": s["W"][:1]})
    with pytest.raises(ValueError, match="C"):
        ResidualReactivePolicy(gp.compile(), 1, **{**s, "C": s["C"][:3]})
    with pytest.raises(ValueError, match="reward"):
        search = _search()
        search.draw(0, 1, True, np.random.default_rng(0))
        search.reward(0, -1.0)


def test_the_explored_correction_has_the_asked_spread():
    # sd is scaled so that the correction's standard deviation is `scale` times the prior's
    gp = _gp()
    search = ResidualSearch.create(gp, 1, 0.5, 0.0, np.random.default_rng(0), n_features=256)
    X = np.random.default_rng(1).normal(size=(400, 2))
    values = []
    for k in range(200):
        search.draw(k, k, True, np.random.default_rng(100 + k))
        C = search.tries[k]["C"]
        phi = np.cos(((X - search.x_mean) / search.denom) @ search.W + search.b)
        values.append(phi @ C)
    prior_sd = gp.sigma_ * gp.y_scale_[0]
    assert np.std(values) == pytest.approx(0.5 * prior_sd, rel=0.15)


@settings(max_examples=40, deadline=None)
@given(
    rewards=st.lists(st.one_of(st.none(), st.floats(0.0, 2.0)), min_size=1, max_size=12),
    n_best=st.integers(1, 6),
)
def test_the_update_is_a_reward_weighted_mean_of_the_best_tries(rewards, n_best):
    search = _search()
    rng = np.random.default_rng(7)
    for i, r in enumerate(rewards):
        search.draw(i, 1000 + i, True, rng)
        search.reward(i, r)
    before = search.C.copy()
    changed = search.update(n_best)
    graded = sorted(((r, -i) for i, r in enumerate(rewards) if r), reverse=True)[:n_best]
    if not graded:
        assert not changed and np.array_equal(search.C, before)
        return
    best = [search.tries[-i] for _, i in graded]
    R = np.array([r for r, _ in graded])
    expected = sum(r * t["C"] for r, t in zip(R, best, strict=True)) / R.sum()
    np.testing.assert_allclose(search.C, expected, atol=1e-12)
    stack = np.stack([t["C"] for t in best])
    assert np.all(search.C >= stack.min(axis=0) - 1e-12)
    assert np.all(search.C <= stack.max(axis=0) + 1e-12)


def test_the_search_round_trips_through_json_exactly():
    search = _search()
    search.draw(0, 5, True, np.random.default_rng(0))
    search.reward(0, 1.5)
    search.draw(1, 6, False, np.random.default_rng(1))
    search.update(3)
    again = ResidualSearch.from_dict(json.loads(json.dumps(search.to_dict())))
    for k, v in search.residual().items():
        np.testing.assert_array_equal(again.residual()[k], v)
    assert again.tries[1]["reward"] is None and again.tries[0]["explored"]
    np.testing.assert_array_equal(again.tries[0]["C"], search.tries[0]["C"])


ARMS = (-0.4, -0.2, 0.0, 0.2)


def _arm_search(seed=1):
    gp = _gp()
    return ResidualSearch.create(gp, 1, 0.0, 0.0, np.random.default_rng(seed), gains=ARMS)


def test_gain_arms_explore_only_their_gains_and_settle_on_the_best_posterior_mean():
    search = _arm_search()
    rng = np.random.default_rng(3)
    rewards = {-0.4: 0.2, -0.2: 2.0, 0.0: 1.0, 0.2: 0.0}  # -0.2 always succeeds
    for i in range(40):
        search.draw(i, 100 + i, True, rng)
        g = float(search.tries[i]["g"][0])
        assert g in ARMS and ARMS[search.tries[i]["arm"]] == g
        search.reward(i, rewards[g])
    np.testing.assert_array_equal(search.C, 0.0)  # scale 0: no features explored
    assert search.update(10) and search.g[0] == -0.2
    counts = search.arm_counts()
    assert counts[ARMS.index(-0.2)].sum() == max(c.sum() for c in counts)  # Thompson exploits
    # a trial that does not explore runs the best arm, and counts for it
    search.draw(40, 140, False, rng)
    assert search.tries[40]["arm"] == ARMS.index(-0.2) and not search.tries[40]["explored"]


def test_an_ungraded_arm_search_keeps_its_gain():
    search = _arm_search()
    search.draw(0, 5, True, np.random.default_rng(0))
    assert not search.update(3) and search.g[0] == 0.0  # no reward yet: nothing moves


def test_gain_arms_round_trip_and_are_validated():
    search = _arm_search()
    search.draw(0, 5, True, np.random.default_rng(0))
    search.reward(0, 1.0)
    again = ResidualSearch.from_dict(json.loads(json.dumps(search.to_dict())))
    np.testing.assert_array_equal(again.arms, search.arms)
    np.testing.assert_array_equal(again.arm_counts(), search.arm_counts())
    old = search.to_dict()
    del old["arms"]  # a search saved before gain arms existed has none
    assert len(ResidualSearch.from_dict(old).arms) == 0
    for bad in ([-1.0, 0.0], [0.1, 0.2], [0.0, 0.0], [0.0, np.nan]):
        with pytest.raises(ValueError, match="gains"):
            ResidualSearch.create(_gp(), 1, 0.0, 0.0, np.random.default_rng(0), gains=bad)


def test_the_configs_gains_are_sorted_with_zero_and_validated():
    cfg = LearnerConfig.from_dict({"exploration": {"gains": [0.2, -0.3]}})
    assert cfg.exploration.gains == (-0.3, 0.0, 0.2)
    assert LearnerConfig.from_dict(cfg.to_dict()).exploration.gains == (-0.3, 0.0, 0.2)
    with pytest.raises(ValueError, match=r"exploration.gains\[1\]"):
        LearnerConfig.from_dict({"exploration": {"gains": [0.1, -1.5]}})
    with pytest.raises(TypeError, match=r"exploration\.gains"):
        LearnerConfig.from_dict({"exploration": {"gains": "0.1"}})


def test_practice_searches_the_gain_arms_and_the_skill_runs_the_one_it_graded():
    learner = _learner(toy.WEAK, reactive=True, target=1.0, gains=ARMS, scale=0.0)
    learner.practise()
    search = learner.exploration.residuals["drive"]
    tried = {float(t["g"][0]) for t in search.tries.values()}
    assert tried <= set(ARMS) and len(tried) > 1
    # the skill runs the gain its last version ran (the best arm at its refit), not a later
    # count's best: no refit comes after the last window
    g = learner.skill.policies["drive"].residual["g"][0]
    assert g == search.g[0] and g in ARMS


def _two_style_demos():
    out = [
        toy.demonstrate(i, 12.0 if i % 2 else 6.0, "hard" if i % 2 else "soft") for i in range(8)
    ]
    out += [toy.demonstrate(8 + i, 1.0, "soft") for i in range(2)]  # failures, for the critic
    return toy.DemoSet("reach", ["pos", "vel"], ["push"], ["t0", "t1", "t2", "t3"], out)


def test_a_searched_mix_of_the_styles_is_kept_where_its_trials_succeeded():
    # the mentor grades a trial a success only while the policies learn less from the "hard"
    # style than from the other: practice must find such a mix and keep it
    cfg = dict(max_trials=24, batch_size=4, workers=1, n_subset=40, stride=2, window=8)
    config = LearnerConfig.from_dict({**cfg, "target": 1.0}).replace({"credit": {"search": True}})
    learner = Learner(toy.skill(), _two_style_demos(), toy.TASK, config)

    def human(index, trial, ev):
        mixes = learner.exploration.mixes
        ok = bool(mixes.weights(mixes.current, ["hard"])[0] < 1.0)
        return Evaluation(float(ok), ok, float(ok), dict(ev.transition_scores))

    learner.learn_from_demonstrations()
    learner.practise(human=human)
    mixes = learner.exploration.mixes
    assert sorted(set(mixes.of_trial.values())) != [0]  # more than one mix was tried
    assert learner.exploration.settled
    hard = np.array([d.style == "hard" for d in learner.demos])
    w = learner.skill.demo_weights
    assert np.all(w[hard] < 1.0) and np.all(w[~hard] == 1.0)
    # the skill's policies are those refitted on the kept mix, not the demonstrations' own
    assert not np.array_equal(
        learner.skill.policies["drive"].gp.alpha_, learner.lfd_skill.policies["drive"].gp.alpha_
    )
    table = learner.skill.meta["style_mixes"]
    assert [m["kept"] for m in table].count(True) == 1
    assert sum(m["successes"] + m["failures"] for m in table) == len(learner.records)
    # no per-trial credit ran: the weights are exactly the mix's
    np.testing.assert_array_equal(
        w, mixes.weights(mixes.bandit.best(), [d.style for d in learner.demos])
    )


def _learner(task=toy.TASK, reactive=False, gains=(), scale=0.1, **kw):
    cfg = dict(max_trials=16, batch_size=4, workers=1, n_subset=40, stride=2, window=8)
    cfg.update(max_fit_points=80, **kw)
    explore = {"reactive": reactive, "gains": gains, "scale": scale}
    config = LearnerConfig.from_dict(cfg).replace({"exploration": explore})
    return Learner(toy.skill(), toy.demos(), task, config)


def test_reactive_policies_explore_and_learn_a_correction():
    # the weak robot fails often: practice goes on past its first window and refits
    learner = _learner(toy.WEAK, reactive=True, target=1.0)
    learner.practise()
    assert len(learner.records) == 16
    explored = [r.explored["drive"]["explored"] for r in learner.records]
    assert 0 < sum(explored) < len(explored)  # some trials run the skill itself
    assert all(r.explored["drive"]["reward"] is not None for r in learner.records)
    pm = learner.skill.policies["drive"]
    search = learner.exploration.residuals["drive"]
    assert pm.residual is not None and np.any(search.C)
    # the saved skill runs the learned correction: same trials as the skill in memory
    np.testing.assert_array_equal(pm.residual["C"], search.C)


def test_a_refit_that_grades_worse_is_rolled_back_and_the_champion_returned():
    # the mentor grades the first window's trials successes (but one) and every later one a
    # failure: the refitted policies grade worse than the demonstrations' own, so practice
    # rolls them back and returns the demonstrations' policies
    def human(index, trial, ev):
        ok = index < 8 and index != 0
        return Evaluation(float(ok), ok, float(ok), dict(ev.transition_scores))

    learner = _learner(target=1.0, add_trial_data=True)
    learner.learn_from_demonstrations()
    lfd = learner.lfd_skill  # (the skill learn_from_demonstrations returns is practised on)
    learner.practise(human=human)
    outcomes = [v["outcome"] for v in learner.state.versions]
    assert outcomes[:2] == ["champion", "rolled back"]
    assert learner.state.champion["version"] == 0
    np.testing.assert_array_equal(
        learner.skill.policies["drive"].gp.alpha_, lfd.policies["drive"].gp.alpha_
    )
    assert "rolled back" in learner.skill.meta["rollbacks"][0]


def test_a_version_stopped_within_its_first_window_does_not_replace_the_champion():
    # the first window grades 7 of 8 (below the target 0.9), every later trial a success:
    # the stop rule fires 4 trials into the refitted version, whose 4 of 4 (Laplace 5/6) beat
    # the champion's 7 of 8 (8/10) but are no whole window and make a higher rate only 0.60
    # likely: the champion's policies return
    def human(index, trial, ev):
        ok = index != 0
        return Evaluation(float(ok), ok, float(ok), dict(ev.transition_scores))

    learner = _learner(target=0.9, add_trial_data=True)
    learner.learn_from_demonstrations()
    learner.practise(human=human)
    assert len(learner.records) == 12 and learner.learned()
    versions = learner.state.versions
    assert [(v["trials"], v["outcome"]) for v in versions] == [
        (8, "champion"),
        (4, "rolled back"),
    ]
    np.testing.assert_array_equal(
        learner.skill.policies["drive"].gp.alpha_, learner.lfd_skill.policies["drive"].gp.alpha_
    )
    assert "less than a window" in learner.skill.meta["rollbacks"][0]


def test_a_short_version_that_is_likely_better_replaces_the_champion():
    # the first window grades 4 of 8, every later trial a success: 4 of 4 against 4 of 8
    # make a higher rate 0.94 likely, so the refitted version is kept though it ran only 4
    def human(index, trial, ev):
        ok = index >= 4
        return Evaluation(float(ok), ok, float(ok), dict(ev.transition_scores))

    learner = _learner(target=0.9, add_trial_data=True)
    learner.learn_from_demonstrations()
    learner.practise(human=human)
    assert len(learner.records) == 12 and learner.learned()
    assert [(v["trials"], v["outcome"]) for v in learner.state.versions] == [
        (8, "champion"),
        (4, "champion"),
    ]
    assert not np.array_equal(
        learner.skill.policies["drive"].gp.alpha_, learner.lfd_skill.policies["drive"].gp.alpha_
    )


def test_prob_better_is_exact_and_complementary():
    from compskill.learning.bandit import prob_better

    assert prob_better(0, 0, 0, 0) == pytest.approx(0.5)
    assert prob_better(8, 0, 15, 5) == pytest.approx(0.9086, abs=1e-4)
    rng = np.random.default_rng(0)
    p, q = rng.beta(5, 1, 200_000), rng.beta(18, 4, 200_000)
    assert prob_better(4, 0, 17, 3) == pytest.approx(np.mean(p > q), abs=5e-3)
    for s1, f1, s0, f0 in [(3, 2, 2, 3), (0, 5, 1, 0), (10, 10, 7, 1)]:
        assert prob_better(s1, f1, s0, f0) + prob_better(s0, f0, s1, f1) == pytest.approx(1.0)
    with pytest.raises(ValueError, match="than_failures"):
        prob_better(1, 1, 1, -1)


def test_refit_is_validated():
    with pytest.raises(ValueError, match=r"practice\.refit"):
        LearnerConfig.from_dict({"practice": {"refit": "never"}})
    with pytest.raises(ValueError, match=r"exploration\.exploit"):
        LearnerConfig.from_dict({"exploration": {"exploit": 1.5}})
    with pytest.raises(TypeError, match=r"exploration\.reactive"):
        LearnerConfig.from_dict({"exploration": {"reactive": "drive"}})


def test_a_damaged_correction_is_refused_naming_the_part(tmp_path):
    from compskill.learning.skill import LearnedSkill

    learner = _learner(toy.WEAK, reactive=True, target=1.0)
    learner.practise()
    learner.skill.save(tmp_path / "skill")
    LearnedSkill.load(tmp_path / "skill")  # intact: loads
    meta_path = tmp_path / "skill" / "learned.json"
    meta = json.loads(meta_path.read_text())
    meta["policies"]["drive"]["residual"]["C"] = [[1.0]]
    meta_path.write_text(json.dumps(meta))
    with pytest.raises(ValueError, match=r"policies\.drive\.residual\.C: expected shape"):
        LearnedSkill.load(tmp_path / "skill")
    bad = learner.exploration.residuals["drive"].to_dict()
    bad["b"] = bad["b"][:-1]
    with pytest.raises(ValueError, match=r"residual search\.W: expected shape"):
        ResidualSearch.from_dict(bad)


class _Lenient:
    """A critic that takes every trial for a success."""

    def __init__(self, critic):
        self.critic = critic

    def evaluate(self, trial):
        ev = self.critic.evaluate(trial)
        return Evaluation(1.0, True, ev.score, dict(ev.transition_scores))

    def __getattr__(self, name):
        return getattr(self.critic, name)


@pytest.mark.parametrize("net_verdict", [True, False])
def test_a_trial_the_net_ended_as_a_failure_is_never_graded_a_success(net_verdict):
    # toy.WEAK: many trials end in the failure place PF_fail through t3
    learner = _learner(toy.WEAK, max_trials=8, target=1.0)
    assert learner.config.critic.net_verdict is True  # the default
    learner.config.critic.net_verdict = net_verdict
    learner.learn_from_demonstrations()
    learner.state.skill.critic = _Lenient(learner.state.skill.critic)
    learner.practise()
    failed = [r for r in learner.records if r.outcome == "failure"]
    assert failed  # the weak robot fails
    assert all(r.graded_success is not net_verdict for r in failed)
    assert all(r.extra["failed_by_net"] is net_verdict for r in failed)
    assert all(r.graded_success for r in learner.records if r.outcome == "success")


@pytest.mark.parametrize(("task", "target", "n"), [(toy.WEAK, 1.0, 16), (toy.TASK, 0.5, 8)])
def test_a_run_resumed_after_its_last_batch_goes_no_further(tmp_path, task, target, n):
    # killed after the last batch's checkpoint: at the end of the budget (the weak robot), or
    # once learned (the reachable target): the resumed run runs no trial and grades no
    # empty version
    from compskill.learning.checkpoint import load_checkpoint, save_checkpoint

    learner = _learner(task, target=target)
    learner.practise()
    learner.lfd_skill.save(tmp_path / "lfd_skill")
    save_checkpoint(learner, tmp_path)
    again = _learner(task, target=target)
    load_checkpoint(again, tmp_path)
    again.practise()
    assert len(again.records) == len(learner.records) == n
    assert again.state.versions == learner.state.versions
    assert again.skill.meta.get("rollbacks") == learner.skill.meta.get("rollbacks")
