"""The learner's settings: :class:`LearnerConfig`, made of one small config per part.

==================  =====================================================================
``policies``        :class:`PolicyConfig`: fitting from demonstrations (step 3)
``exploration``     :class:`ExplorationConfig`: Thompson sampling in practice
``adaptation``      :class:`AdaptationConfig`: Eq. (3)/(4) and recovery transitions (7-9)
``credit``          :class:`CreditConfig`: the demonstration weights (step 11)
``critic``          :class:`CriticConfig`: who grades practice trials (steps 4-6)
``practice``        :class:`PracticeConfig`: trial budget, batches, stop rule (5, 12)
==================  =====================================================================

Times are in seconds; the one setting that counts recorded samples in the data
(:attr:`PolicyConfig.sample_period`) is turned into steps with the demonstrations' own
sample period, so a task that steps at 20 Hz and one at 1 kHz read the same settings alike.
:meth:`LearnerConfig.from_dict` builds a config from a nested dict (``{"practice":
{"max_trials": 50}}``, as :meth:`LearnerConfig.to_dict` and a YAML file write it) or from the
flat dict of earlier versions (``{"max_trials": 50, "stride": 10}``).
"""

from __future__ import annotations

import dataclasses
import os
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from compskill._validation import check_choice, check_int, check_real

__all__ = [
    "AdaptationConfig",
    "CreditConfig",
    "CriticConfig",
    "ExplorationConfig",
    "LearnerConfig",
    "PolicyConfig",
    "PracticeConfig",
    "load_config",
]


def _names(value: Any, name: str) -> tuple[str, ...]:
    """``value`` as a tuple of policy names (a lone string is refused: it is not a tuple)."""
    if (
        isinstance(value, str)
        or not isinstance(value, (list, tuple))
        or not all(isinstance(p, str) for p in value)
    ):
        raise TypeError(f"{name}: expected a tuple of policy names, got {value!r}")
    return tuple(value)


def _gains(value: Any) -> tuple[float, ...]:
    """``exploration.gains`` as a sorted tuple of distinct gains > -1, 0 among them (or ())."""
    if isinstance(value, (str, bytes)) or not isinstance(value, (tuple, list)):
        raise TypeError(f"exploration.gains: expected a list of numbers, got {value!r}")
    if not value:
        return ()
    gains = [
        check_real(g, f"exploration.gains[{i}]", low=-1.0, low_open=True)
        for i, g in enumerate(value)
    ]
    return tuple(sorted(set(float(g) for g in gains) | {0.0}))


def _bool(value: Any, name: str) -> bool:
    if not isinstance(value, bool):
        raise TypeError(f"{name}: expected a bool, got {value!r}")
    return value


@dataclass(slots=True)
class PolicyConfig:
    """Fitting the GP policies from demonstrations (step 3, Eq. (5)-(10)).

    Parameters
    ----------
    n_subset : int, default 200
        Conditioned points per reactive policy (the RRQR target size m, Eq. (9)-(10)).
    max_fit_points : int, default 400
        The hyperparameters are fitted on at most this many points.
    ard : bool, default False
        One length scale per input (beyond the isotropic Eq. (5)).
    gp_noise : float, default 0.1
        Initial noise level of the GPs.
    sample_period : float, default 0.01
        Seconds between the recorded samples a reactive policy keeps as candidates (before
        RRQR); turned into every k-th step with the data's sample period (at 1 kHz: 10).
    n_knots : int or dict of str to int, default 10
        Knots of a contextual policy's motion; a dict gives them per policy name, its key
        ``"default"`` (else 10) serving the other policies.
    learn_conditions : bool or tuple of str, default True
        Learn the switching conditions from the demonstrations (Eq. (4)): of every switching
        transition (True), of none (False), or of the named transitions only.
    add_trial_data : bool, default False
        Successful trials join the policies' data (step 10-11). Off by default: on the
        pendulum's demonstration sets practice gained more without it, and with it the refits
        lowered the success of a new user's swing-up task (``docs/practice.md``); successful
        trials still shape the conditions (Eq. (4)).
    one_rhythm : tuple of str, default ()
        Contextual policies learned from the demonstrations of one rhythm: executions grouped
        by duration, the group holding the median duration trains the policy, whose
        transitions run for that group's median duration.
    rhythm_gap : float, default 0.15
        Seconds between consecutive execution durations that separate two rhythms.
    relabel_weight : float, default 1.0
        Weight of each step of a practice trial the mentor relabelled (its own controls on
        the robot's states, :meth:`~compskill.learning.learner.Learner.practise`'s
        ``relabel``) in the data of the policies whose steps it relabelled, against a
        demonstration's weight (its credit times its score, about 1).
    """

    n_subset: int = 200
    max_fit_points: int = 400
    ard: bool = False
    gp_noise: float = 0.1
    sample_period: float = 0.01
    n_knots: int | dict[str, int] = 10
    learn_conditions: bool | tuple[str, ...] = True
    add_trial_data: bool = False
    one_rhythm: tuple[str, ...] = ()
    rhythm_gap: float = 0.15
    relabel_weight: float = 1.0

    def __post_init__(self) -> None:
        check_int(self.n_subset, "policies.n_subset", low=1)
        check_int(self.max_fit_points, "policies.max_fit_points", low=2)
        _bool(self.ard, "policies.ard")
        check_real(self.gp_noise, "policies.gp_noise", low=0.0, low_open=True)
        check_real(self.sample_period, "policies.sample_period", low=0.0, low_open=True)
        if isinstance(self.n_knots, dict):
            for name, k in self.n_knots.items():
                if not isinstance(name, str):
                    raise TypeError(
                        f"policies.n_knots: expected policy names as keys, got {name!r}"
                    )
                check_int(k, f"policies.n_knots[{name!r}]", low=2)
        else:
            check_int(self.n_knots, "policies.n_knots", low=2)
        if not isinstance(self.learn_conditions, bool):
            value = self.learn_conditions
            if (
                isinstance(value, str)
                or not isinstance(value, (list, tuple))
                or not all(isinstance(t, str) for t in value)
            ):
                raise TypeError(
                    "policies.learn_conditions: expected a bool or a tuple of transition "
                    f"names, got {value!r}"
                )
            self.learn_conditions = tuple(value)
        _bool(self.add_trial_data, "policies.add_trial_data")
        self.one_rhythm = _names(self.one_rhythm, "policies.one_rhythm")
        check_real(self.rhythm_gap, "policies.rhythm_gap", low=0.0, low_open=True)
        check_real(self.relabel_weight, "policies.relabel_weight", low=0.0, low_open=True)

    def stride(self, period: float) -> int:
        """Steps between kept samples for data sampled every ``period`` seconds (>= 1)."""
        check_real(period, "period", low=0.0, low_open=True)
        return max(1, round(self.sample_period / period))


@dataclass(slots=True)
class ExplorationConfig:
    """Exploration in practice by Thompson sampling (:mod:`compskill.learning.exploration`).

    Parameters
    ----------
    policies : tuple of str, default ()
        Policies that explore: a motion-primitive policy tries the demonstrations' recorded
        parameters (plans), a ``one_rhythm`` policy the demonstrations' rhythms, one per batch;
        after practice each keeps its best tried arm.
    prior : float, default 0.0
        Strength of the pooled Beta prior (0: Beta(1, 1) for every arm).
    noise : float, default 0.0
        Gaussian noise on a tried plan, as a fraction of each parameter's standard deviation
        over the demonstrations.
    reactive : bool or tuple of str, default False
        Reactive GP policies that explore around their mean in practice and learn a correction
        from the trials by reward-weighted regression (:mod:`compskill.learning.policy_search`):
        every one (True), none (False) or the named ones. Off by default: on the pendulum's
        demonstration sets 11-15 it gained less than practice without it
        (``docs/practice.md``).
    scale : float, default 0.1
        Size of a reactive policy's exploration, as a fraction of its GP's prior standard
        deviation (0: no reactive exploration).
    gain : float, default 0.1
        Standard deviation of a reactive policy's explored gain (its whole output times
        ``1 + g``); unused when ``gains`` is given.
    gains : tuple of float, default ()
        The gains ``g`` a reactive policy may run, searched as the arms of a bandit (Thompson
        sampling on each arm's rewards; after each refit the policy runs its best arm) in
        place of a Gaussian step around ``g``: a search that jumps, where the success is not
        smooth in the gain. Each must exceed -1; 0 (the policy as fitted) is added if
        missing.
    exploit : float, default 0.25
        Share of the practice trials that run the reactive policies' learned correction
        without exploring (trials of the skill as it stands).
    n_best : int, default 10
        The reward-weighted update averages the best this many tries.
    """

    policies: tuple[str, ...] = ()
    prior: float = 0.0
    noise: float = 0.0
    reactive: bool | tuple[str, ...] = False
    scale: float = 0.1
    gain: float = 0.1
    gains: tuple[float, ...] = ()
    exploit: float = 0.25
    n_best: int = 10

    def __post_init__(self) -> None:
        self.policies = _names(self.policies, "exploration.policies")
        check_real(self.prior, "exploration.prior", low=0.0)
        check_real(self.noise, "exploration.noise", low=0.0)
        if not isinstance(self.reactive, bool):
            self.reactive = _names(self.reactive, "exploration.reactive")
        check_real(self.scale, "exploration.scale", low=0.0)
        check_real(self.gain, "exploration.gain", low=0.0)
        self.gains = _gains(self.gains)
        check_real(self.exploit, "exploration.exploit", low=0.0, high=1.0)
        check_int(self.n_best, "exploration.n_best", low=1)

    def explores(self, policy: str) -> bool:
        """Whether reactive policy ``policy`` explores in practice."""
        if self.scale == 0 and self.gain == 0 and not self.gains:
            return False
        return self.reactive if isinstance(self.reactive, bool) else policy in self.reactive


@dataclass(slots=True)
class AdaptationConfig:
    """Adapting the net on graded failures (steps 7-9, :mod:`compskill.learning.adaptation`).

    Parameters
    ----------
    kappa : float, default 0.7
        Eq. (3)'s decay factor of the weakest transition's firing probability, in (0, 1).
    floor : float, default 0.3
        The firing probability below which Eq. (4) rebuilds the condition.
    condition_n_std : float, default 2.0
        Tolerance of Eq. (4)'s conditions, in weighted standard deviations (also for the
        conditions learned from the demonstrations).
    condition_spread : {"successes", "all_trials"}, default "successes"
        Where a rebuild takes its tolerance from: the successful trials' firing states, or at
        least ``condition_n_std`` times the spread of every practice trial's.
    blame : {"scored", "labelled"}, default "scored"
        Which transitions a failure can be blamed on: any scored switching transition that
        ran, or only those the mentor's labels score.
    recovery_after : int, default 2
        Failures through the same dead end before a recovery transition is added.
    """

    kappa: float = 0.7
    floor: float = 0.3
    condition_n_std: float = 2.0
    condition_spread: str = "successes"
    blame: str = "scored"
    recovery_after: int = 2

    def __post_init__(self) -> None:
        check_real(self.kappa, "adaptation.kappa", low=0.0, high=1.0, low_open=True, high_open=True)
        check_real(self.floor, "adaptation.floor", low=0.0, high=1.0)
        check_real(self.condition_n_std, "adaptation.condition_n_std", low=0.0, low_open=True)
        check_choice(
            self.condition_spread, "adaptation.condition_spread", ("successes", "all_trials")
        )
        check_choice(self.blame, "adaptation.blame", ("scored", "labelled"))
        check_int(self.recovery_after, "adaptation.recovery_after", low=1)


@dataclass(slots=True)
class CreditConfig:
    """The demonstration weights (step 11, :mod:`compskill.learning.credit`).

    Parameters
    ----------
    lr : float, default 0.3
        Learning rate of the weights.
    by : {"style", "demo"}, default "style"
        Credit the mentor's styles (a style's demonstrations share one weight) or each
        demonstration.
    min_weight, max_weight : float, default 0.02, 5.0
        Bounds of a demonstration's weight (the mean weight is kept at 1).
    search : bool, default True
        Search the styles' weights as the arms of a bandit
        (:class:`~compskill.learning.exploration.MixArms`) in place of the per-trial update:
        each batch runs the policies refitted on one mix (every style 1, or one style's
        weight times one of ``cuts``), drawn by Thompson sampling on the graded successes of
        the trials that ran each, and the skill keeps the best. Needs two styles among the
        successful demonstrations (with fewer, the per-trial update runs). False: the
        per-trial update alone (``lr``), which can feed a failing style
        (``docs/practice.md``).
    cuts : tuple of float, default (0.3, 0.1)
        The factors in (0, 1) a searched mix scales one style's weight by.
    """

    lr: float = 0.3
    by: str = "style"
    min_weight: float = 0.02
    max_weight: float = 5.0
    search: bool = True
    cuts: tuple[float, ...] = (0.3, 0.1)

    def __post_init__(self) -> None:
        check_real(self.lr, "credit.lr", low=0.0)
        check_choice(self.by, "credit.by", ("style", "demo"))
        check_real(self.min_weight, "credit.min_weight", low=0.0, low_open=True)
        check_real(self.max_weight, "credit.max_weight", low=self.min_weight)
        _bool(self.search, "credit.search")
        if isinstance(self.cuts, (str, bytes)) or not isinstance(self.cuts, (tuple, list)):
            raise TypeError(f"credit.cuts: expected a list of numbers, got {self.cuts!r}")
        if not self.cuts:
            raise ValueError("credit.cuts: expected at least one factor, got none")
        self.cuts = tuple(
            check_real(c, f"credit.cuts[{i}]", low=0.0, high=1.0, low_open=True, high_open=True)
            for i, c in enumerate(self.cuts)
        )


@dataclass(slots=True)
class CriticConfig:
    """Who grades the practice trials (steps 4-6).

    Parameters
    ----------
    human_trials : int or None, default None
        The practice trials the ``human`` callback sees: the first ``human_trials`` (None:
        every one); the critic alone grades the others.
    refit : bool, default False
        After each batch in which the human graded trials, refit the critic on the
        demonstrations and every trial the human graded, with the human's grades as labels.
    net_verdict : bool, default True
        A trial whose net reached one of the skill's failure places, or that the safety layer
        stopped, is graded a failure whatever the critic's success model says (the mentor's
        definition names those outcomes failures); its score and per-transition scores stay
        the critic's. False: the critic's success model alone grades every trial.
    """

    human_trials: int | None = None
    refit: bool = False
    net_verdict: bool = True

    def __post_init__(self) -> None:
        if self.human_trials is not None:
            check_int(self.human_trials, "critic.human_trials", low=0)
        _bool(self.refit, "critic.refit")
        _bool(self.net_verdict, "critic.net_verdict")


@dataclass(slots=True)
class PracticeConfig:
    """The practice loop (steps 5-12, :mod:`compskill.learning.practice`).

    Parameters
    ----------
    max_trials : int, default 150
        Trial budget.
    batch_size : int, default 4
        Trials run in parallel batches of this size.
    window, target : int, float, default 20, 0.9
        Stop when the graded success rate over the last ``window`` trials reaches ``target``.
    decision_period : float, default 0.01
        Seconds between decision epochs while waiting in a place.
    workers : int or None, default None
        Worker processes (None: all cores).
    refit : {"window", "batch"}, default "window"
        When the policies are refitted on what practice learned. ``"window"``: after every
        ``window`` trials, each version of the policies running (and being graded over) a
        whole window; a refit whose window grades worse than the best version so far (the
        champion, its grades pooled over every window it ran) is rolled back, the champion
        runs the next window, and practice returns the champion's policies, so it never
        returns policies that grade worse than the ones it was given. ``"batch"``: after every
        batch, without rollback (the behaviour of earlier versions).
    """

    max_trials: int = 150
    batch_size: int = 4
    window: int = 20
    target: float = 0.9
    decision_period: float = 0.01
    workers: int | None = None
    refit: str = "window"

    def __post_init__(self) -> None:
        check_int(self.max_trials, "practice.max_trials", low=0)
        check_int(self.batch_size, "practice.batch_size", low=1)
        check_int(self.window, "practice.window", low=1)
        check_real(self.target, "practice.target", low=0.0, high=1.0)
        check_real(self.decision_period, "practice.decision_period", low=0.0, low_open=True)
        if self.workers is not None:
            check_int(self.workers, "practice.workers", low=1)
        check_choice(self.refit, "practice.refit", ("window", "batch"))


# the flat names of earlier versions: flat name -> (part, field)
_FLAT = {
    **{n: ("policies", n) for n in ("n_subset", "max_fit_points", "ard", "gp_noise")},
    **{n: ("policies", n) for n in ("n_knots", "learn_conditions", "add_trial_data")},
    "one_rhythm": ("policies", "one_rhythm"),
    "rhythm_gap": ("policies", "rhythm_gap"),
    "sample_period": ("policies", "sample_period"),
    "explore": ("exploration", "policies"),
    "explore_prior": ("exploration", "prior"),
    "explore_noise": ("exploration", "noise"),
    **{n: ("adaptation", n) for n in ("kappa", "floor", "condition_n_std", "condition_spread")},
    "blame": ("adaptation", "blame"),
    "recovery_after": ("adaptation", "recovery_after"),
    "demo_lr": ("credit", "lr"),
    "credit": ("credit", "by"),
    "min_demo_weight": ("credit", "min_weight"),
    "max_demo_weight": ("credit", "max_weight"),
    "human_trials": ("critic", "human_trials"),
    "refit_critic": ("critic", "refit"),
    **{n: ("practice", n) for n in ("max_trials", "batch_size", "window", "target", "refit")},
    "decision_period": ("practice", "decision_period"),
    "workers": ("practice", "workers"),
}
# the flat dicts of earlier versions counted the kept samples in steps of 1 kHz data
_FLAT_STRIDE_PERIOD = 0.001
# Settings added after runs were saved without them, with the value those runs ran with
# (LearnerConfig.from_saved): each differs from today's default.
_SAVED_BEFORE: dict[tuple[str, str], Any] = {
    ("credit", "search"): False,
    ("critic", "net_verdict"): False,
    ("practice", "refit"): "batch",
}


@dataclass(slots=True)
class LearnerConfig:
    """Settings of the composite learner, one part per job (see the module docstring).

    Parameters
    ----------
    policies : PolicyConfig
    exploration : ExplorationConfig
    adaptation : AdaptationConfig
    credit : CreditConfig
    critic : CriticConfig
    practice : PracticeConfig
    seed : int, default 0
        Experiment seed (split with ``SeedSequence.spawn``).
    """

    policies: PolicyConfig = field(default_factory=PolicyConfig)
    exploration: ExplorationConfig = field(default_factory=ExplorationConfig)
    adaptation: AdaptationConfig = field(default_factory=AdaptationConfig)
    credit: CreditConfig = field(default_factory=CreditConfig)
    critic: CriticConfig = field(default_factory=CriticConfig)
    practice: PracticeConfig = field(default_factory=PracticeConfig)
    seed: int = 0

    def __post_init__(self) -> None:
        for name, part in _PARTS.items():
            if not isinstance(getattr(self, name), part):
                raise TypeError(
                    f"{name}: expected a {part.__name__}, got {type(getattr(self, name)).__name__}"
                )
        check_int(self.seed, "seed", low=0)

    def to_dict(self) -> dict[str, Any]:
        """The nested dict (JSON- and YAML-serialisable) that :meth:`from_dict` reads."""
        return dataclasses.asdict(self)

    @classmethod
    def from_saved(cls, settings: Mapping[str, Any]) -> LearnerConfig:
        """The settings a run folder saved (its ``config.json``'s ``learner``), as
        :meth:`from_dict` reads them, but the settings whose defaults changed after earlier
        versions saved runs without them (:data:`_SAVED_BEFORE`) take the value those
        versions ran with, so a resumed run goes on as it began: ``credit.search`` and
        ``critic.net_verdict`` False, ``practice.refit`` ``"batch"`` (the refit after every
        batch; since then it skips the last batch's refit).

        Raises
        ------
        TypeError, ValueError
            As :meth:`from_dict`.
        """
        if not isinstance(settings, Mapping):
            raise TypeError(f"settings: expected a mapping, got {type(settings).__name__}")
        saved = dict(settings)
        for (part, name), value in _SAVED_BEFORE.items():
            flat = [k for k, (p, n) in _FLAT.items() if (p, n) == (part, name)]
            if any(k in saved for k in flat if k != part):
                continue  # given by its flat name
            given = saved.get(part)
            if isinstance(given, str) and part in _FLAT:  # flat, of an earlier version
                saved[part] = {_FLAT[part][1]: given, name: value}
            elif given is None or (isinstance(given, Mapping) and name not in given):
                saved[part] = {**(given or {}), name: value}
        return cls.from_dict(saved)

    def replace(self, settings: Mapping[str, Any] | None = None, **kw: Any) -> LearnerConfig:
        """A copy with ``settings`` (nested or flat, as :meth:`from_dict`) and ``kw`` applied."""
        return LearnerConfig.from_dict({**(settings or {}), **kw}, base=self)

    @classmethod
    def from_dict(
        cls, settings: Mapping[str, Any], *, base: LearnerConfig | None = None
    ) -> LearnerConfig:
        """A config from a nested or flat dict; what it leaves out comes from ``base``.

        Parameters
        ----------
        settings : mapping
            Nested (``{"practice": {"max_trials": 50}, "seed": 1}``) or flat with the names
            of earlier versions (``{"max_trials": 50, "demo_lr": 0.2}``; a flat ``stride``
            counts steps of 1 kHz data); the two may be mixed.
        base : LearnerConfig, optional
            The settings not given (default: the defaults).

        Raises
        ------
        ValueError
            If a key is unknown (the error names it and the allowed ones) or a value invalid.
        TypeError
            If ``settings`` is not a mapping, or a part is not one.
        """
        if not isinstance(settings, Mapping):
            raise TypeError(f"settings: expected a mapping, got {type(settings).__name__}")
        base = base if base is not None else cls()
        parts = {name: dataclasses.asdict(getattr(base, name)) for name in _PARTS}
        seed = base.seed
        for key, value in settings.items():
            if key == "seed":
                seed = value
            elif key in _PARTS and (key not in _FLAT or isinstance(value, Mapping)):
                if not isinstance(value, Mapping):
                    raise TypeError(f"{key}: expected a mapping of settings, got {value!r}")
                allowed = sorted(parts[key])
                for k, v in value.items():
                    if k not in parts[key]:
                        raise ValueError(
                            f"{key}.{k}: unknown setting; {key} has {', '.join(allowed)}"
                        )
                    parts[key][k] = v
            elif key == "stride":
                check_int(value, "stride", low=1)
                parts["policies"]["sample_period"] = value * _FLAT_STRIDE_PERIOD
            elif key in _FLAT:
                part, name = _FLAT[key]
                parts[part][name] = value
            else:
                raise ValueError(
                    f"{key}: unknown setting; expected one of {', '.join(sorted(_PARTS))}, "
                    f"seed, or a flat name ({', '.join(sorted([*_FLAT, 'stride']))})"
                )
        for p in ("policies", "exploration"):  # YAML and JSON give lists
            for k in ("one_rhythm", "policies"):
                v = parts[p].get(k)
                if isinstance(v, list):
                    parts[p][k] = tuple(v)
        return cls(**{name: _PARTS[name](**parts[name]) for name in _PARTS}, seed=seed)


_PARTS: dict[str, type] = {
    "policies": PolicyConfig,
    "exploration": ExplorationConfig,
    "adaptation": AdaptationConfig,
    "credit": CreditConfig,
    "critic": CriticConfig,
    "practice": PracticeConfig,
}


def load_config(
    path: str | os.PathLike[str], *, base: LearnerConfig | None = None
) -> LearnerConfig:
    """The learner's settings from a YAML file (nested or flat, as :meth:`LearnerConfig.from_dict`).

    Parameters
    ----------
    path : path-like
        The YAML file, e.g. ``practice: {max_trials: 50}``; an empty file gives ``base``.
    base : LearnerConfig, optional
        The settings the file does not give (default: the defaults).

    Raises
    ------
    FileNotFoundError
        If ``path`` does not exist.
    ValueError
        If the file is not UTF-8 YAML within a skill file's limits
        (:func:`compskill.petri.loads_yaml`), not a mapping, or names an unknown setting (the
        error names the file, the key and the allowed ones) or an invalid value.
    """
    from compskill.petri.definition import loads_yaml, read_utf8

    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"{path}: no such learner config file")
    # within a skill file's limits: a YAML bomb would otherwise reach the error messages
    settings = loads_yaml(read_utf8(path), str(path)) or {}
    if not isinstance(settings, Mapping):
        raise ValueError(f"{path}: expected a mapping of settings, got {type(settings).__name__}")
    try:
        return LearnerConfig.from_dict(settings, base=base)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{path}: {exc}") from exc
