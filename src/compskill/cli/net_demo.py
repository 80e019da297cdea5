"""``compskill net-demo --out DIR``: the adaptive Petri net end to end on a synthetic signal.

What it shows, and what it does not: the built-in nunchaku skill (paper Fig. 5) is loaded and
validated, then run by :func:`compskill.petri.simulate` against a *synthetic* state signal, not
a robot or a physics simulation. In that signal the (noisy) wrist force grows as the arm swings,
the chain presses on the back of the hand for a while after the release, and the regrasp works
only if t2 was decided on a measured wrist force in ``RELEASE_BAND``: a stand-in for "the
switching condition from the mentor is not the best one for the robot" (Section IV). After a
first batch of episodes the release t2 is adapted by Eq. (3) and, its probability falling below
the floor, by Eq. (4) from the states at which t2 fired, weighted by each episode's outcome
(1 for success, 0.05 for failure); a second batch runs with the adapted net. The adapted net is
saved as YAML, PNML, DOT and PNG, each episode's firing trace as JSON Lines and the episode
summaries (with their seeds) as JSON, and a summary table is printed.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["register", "run", "run_demo"]

RELEASE_BAND = (20.3, 23.0)  # measured release forces (N) at which the synthetic regrasp works


def _signal(net: Any, rng: np.random.Generator) -> Any:
    """A synthetic state signal reacting to the running actions; see the module docstring."""
    idx = {n: i for i, n in enumerate(net.state_names)}
    growth = rng.uniform(2.0, 4.0)  # N/s of swing-up
    noise = rng.normal(0.0, 0.8, size=20_001)  # the load cell's noise, N
    episode: dict[str, float] = {}

    def state(t: float, running: tuple[str, ...]) -> np.ndarray:
        x = np.zeros(len(idx))
        k = min(round(t * 1000), len(noise) - 1)
        if "t2" in running and "release_t" not in episode:
            episode["release_t"] = t
            episode["release_force"] = episode["last_force"]  # the state t2 was decided on
        released = episode.get("release_t")
        if released is None:
            episode["last_force"] = 12.0 + growth * t + noise[k]
            x[idx["wrist_force"]] = episode["last_force"]
            x[idx["touch_fingers"]] = 8.0
        else:
            x[idx["wrist_force"]] = 3.0
            rolling = released + 0.25 < t < released + 0.85
            x[idx["touch_back"]] = 6.0 if rolling else 0.0
            lo, hi = RELEASE_BAND
            good = lo <= episode["release_force"] <= hi
            if good and ("t4" in running or "regrasp_t" in episode):
                episode.setdefault("regrasp_t", t)
                x[idx["touch_fingers"]] = 8.0 if t - episode["regrasp_t"] > 0.1 else 0.0
        return x

    state.episode = episode  # type: ignore[attr-defined]
    return state


def _batch(net: Any, seeds: list[np.random.SeedSequence], first: int) -> list[dict[str, Any]]:
    from compskill.petri import simulate

    rows = []
    for k, ss in enumerate(seeds):
        sig_rng, net_rng = (np.random.default_rng(s) for s in ss.spawn(2))
        fn = _signal(net, sig_rng)
        trace = simulate(net, fn, rng=net_rng, max_time=12.0)
        outcome = net.outcome(trace.final_marking()) or "unfinished"
        rows.append(
            {
                "episode": first + k,
                "seed_entropy": ss.entropy,
                "spawn_key": list(ss.spawn_key),
                "outcome": outcome,
                "release_force": fn.episode.get("release_force"),
                "fired": trace.fired(),
                "trace": trace,
            }
        )
    return rows


def run_demo(out: Path, seed: int = 0, episodes: int = 8) -> list[dict[str, Any]]:
    """Run the demo, write its files into ``out`` and return one summary row per episode.

    Raises
    ------
    compskill.petri.SkillFileError
        If the built-in skill does not validate.
    """
    from compskill._io import atomic_write_json
    from compskill.learning.tasks import skill_file
    from compskill.petri import (
        SkillFileError,
        adapt_transition,
        check_skill_file,
        load_skill,
        save_skill,
    )
    from compskill.petri.draw import write_png
    from compskill.petri.export import write_dot, write_pnml

    path = skill_file("nunchaku_flip")
    problems = check_skill_file(path)
    if problems:
        raise SkillFileError(problems, str(path))
    skill = load_skill(path)
    net = skill.net
    before, after = np.random.SeedSequence(seed).spawn(2)
    rows = _batch(net, before.spawn(episodes), 0)
    ok = [r["outcome"] == "success" for r in rows]
    states = np.vstack([r["trace"].states_at("t2") for r in rows if "t2" in r["fired"]])
    weights = [1.0 if r["outcome"] == "success" else 0.05 for r in rows if "t2" in r["fired"]]
    adapt_transition(
        net,
        "t2",
        kappa=0.5,
        floor=0.6,
        states=states,
        weights=weights,
        reason=f"synthetic batch: {len(ok) - sum(ok)}/{len(ok)} episodes failed after release",
        trial=episodes - 1,
        n_std=1.5,
        rel_tolerance=0.01,
    )
    rows += _batch(net, after.spawn(episodes), episodes)
    out.mkdir(parents=True, exist_ok=True)
    save_skill(skill, out / "nunchaku_flip.adapted.yaml")
    write_pnml(skill, out / "nunchaku_flip.adapted.pnml")
    write_dot(skill, out / "nunchaku_flip.adapted.dot")
    write_png(skill, out / "nunchaku_flip.adapted.png")
    (out / "traces").mkdir(exist_ok=True)
    for r in rows:
        r["trace"].save(out / "traces" / f"episode_{r['episode']:03d}.jsonl")
    summary = [{k: v for k, v in r.items() if k != "trace"} for r in rows]
    atomic_write_json(out / "episodes.json", {"seed": seed, "episodes": summary})
    return rows


def register(subparsers: Any) -> None:
    """Add the ``demo`` command to ``subparsers``."""
    p = subparsers.add_parser(
        "net-demo", help="run the built-in nunchaku net on a synthetic signal, adapt it, save it"
    )
    p.add_argument("--out", "-o", type=Path, required=True, help="folder to write into")
    p.add_argument("--seed", "-s", type=int, default=0, help="experiment seed (>= 0)")
    p.add_argument("--episodes", "-n", type=int, default=8, help="episodes per batch (>= 1)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run the demo and print its summary table; return the exit status."""
    from compskill.cli.net import format_table
    from compskill.petri import SkillFileError

    if args.seed < 0 or args.episodes < 1:
        print("error: --seed must be >= 0 and --episodes >= 1", file=sys.stderr)
        return 2
    if args.out.exists() and not args.out.is_dir():
        print(f"error: --out: {args.out} is not a directory", file=sys.stderr)
        return 2
    try:
        rows = run_demo(args.out, args.seed, args.episodes)
    except SkillFileError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    n = args.episodes
    table = [
        (
            r["episode"],
            "mentor's" if r["episode"] < n else "adapted",
            r["outcome"],
            "-" if r["release_force"] is None else f"{r['release_force']:.1f}",
            len(r["fired"]),
            " ".join(dict.fromkeys(r["fired"])),
        )
        for r in rows
    ]
    print(format_table(("ep", "net", "outcome", "release N", "firings", "transitions"), table))
    rate = [sum(r["outcome"] == "success" for r in rows[i : i + n]) for i in (0, n)]
    lo, hi = RELEASE_BAND
    print(
        f"\nsynthetic signal, not physics: the regrasp succeeds when t2 releases at "
        f"{lo:g}-{hi:g} N.\nsuccesses: {rate[0]}/{n} with the mentor's net, {rate[1]}/{n} after "
        "adapting t2 by Eq. (3) and (4)."
    )
    print(f"files: {', '.join(sorted(p.name for p in args.out.iterdir()))} in {args.out}")
    return 0
