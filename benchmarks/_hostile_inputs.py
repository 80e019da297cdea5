"""Generators of the hostile inputs of ``bench_hostile_input.py``: each writes one input of at
most ``size`` bytes into a folder and returns the :class:`Case` that feeds it to the CLI.

Every generator is deterministic (fixed seeds, no clock), so two runs measure the same bytes.
The cases are grouped by the kind of file a user hands compskill: skill YAML, PNML, HDF5
demonstrations, CSV captures, run folders (``config.json``, a checkpoint's ``state.json``, a
policy's ``.npz``) and the learner's ``--config`` YAML.
"""

from __future__ import annotations

import json
import shutil
import zipfile
import zlib
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import h5py
import numpy as np

__all__ = ["GENERATORS", "Case", "Inputs"]


@dataclass
class Case:
    """One input and the command that reads it.

    ``argv`` follows ``compskill``; ``writes`` are the paths a refusal must leave absent;
    ``expect`` is what a correct compskill does (``accept``, ``refuse`` or ``either``). The
    commands of ``HDF5`` cases with valid data learn with the cheap settings of
    :data:`CHEAP_CONFIG` (a small GP subset), so that their time is the input's, not the
    fit's.
    """

    name: str
    kind: str
    argv: list[str]
    size: int
    expect: str = "refuse"
    writes: list[str] = field(default_factory=list)
    note: str = ""
    cwd: str = ""  # where the command runs (default: the inputs' folder)


@dataclass
class Inputs:
    """Where the inputs go and what they share: the target size and the valid files that a
    run-folder or demonstration case starts from (made once by ``bench_hostile_input``)."""

    root: Path
    size: int
    demos: Path  # a small valid demonstration file (pendulum)
    run: Path  # a valid run folder learned from ``demos`` with no practice
    recorded: Path  # about ``size`` bytes of recorded pendulum demonstrations

    def path(self, name: str) -> Path:
        return self.root / name


_SKILL_HEAD = "format: compskill-skill\nformat_version: 1\nname: hostile\n"
_LEARN = ["--task", "pendulum", "--max-trials", "0", "--workers", "1", "--no-progress"]
#: Learner settings that make learning from demonstrations cheap (the GP fit's subset).
CHEAP_CONFIG = "policies: {n_subset: 40, max_fit_points: 80}\n"


def _fill(head: str, unit: Callable[[int], str], tail: str, size: int) -> str:
    """``head`` + ``unit(0)`` + ``unit(1)`` + ... + ``tail``, at most ``size`` bytes (ASCII)."""
    parts, n, i = [head], len(head) + len(tail), 0
    while True:
        u = unit(i)
        if n + len(u) > size:
            break
        parts.append(u)
        n += len(u)
        i += 1
    parts.append(tail)
    return "".join(parts)


def _write(path: Path, text: str | bytes) -> int:
    data = text.encode("utf-8") if isinstance(text, str) else text
    path.write_bytes(data)
    return len(data)


# -- skill YAML: ``compskill net validate FILE`` -----------------------------------------------
def _validate(inp: Inputs, name: str, text: str | bytes, note: str, expect: str = "refuse") -> Case:
    path = inp.path(f"{name}.yaml")
    size = _write(path, text)
    return Case(name, "skill YAML", ["net", "validate", str(path)], size, expect, note=note)


def yaml_flat_list(inp: Inputs) -> Case:
    text = _fill(_SKILL_HEAD + "state:\n", lambda i: f"- s{i:07d}\n", "", inp.size)
    return _validate(inp, "yaml_flat_list", text, "state: a block list of ~1 M names")


def yaml_flow_list(inp: Inputs) -> Case:
    text = _fill(_SKILL_HEAD + "audit: [", lambda i: "1, ", "1]\n", inp.size)
    return _validate(inp, "yaml_flow_list", text, "audit: a flow list of ~3 M numbers")


def yaml_huge_mapping(inp: Inputs) -> Case:
    text = _fill(_SKILL_HEAD + "places:\n", lambda i: f"  P{i:07d}: {{}}\n", "", inp.size)
    return _validate(inp, "yaml_huge_mapping", text, "places: a mapping of ~0.7 M keys")


def yaml_long_string(inp: Inputs) -> Case:
    head = _SKILL_HEAD + 'description: "'
    text = head + "abcdefghi " * ((inp.size - len(head) - 2) // 10) + '"\n'
    return _validate(inp, "yaml_long_string", text, "one quoted scalar of the whole size")


def yaml_many_nodes(inp: Inputs) -> Case:
    """A well-formed chain net far over MAX_NODES places and transitions."""

    def unit(i: int) -> str:
        return f"  t{i}: {{inputs: [P{i}], outputs: [P{i + 1}]}}\n"

    head = _SKILL_HEAD + "state: [x]\ncontrol: [u]\ntransitions:\n"
    trans = _fill(head, unit, "", inp.size // 2)
    n = trans.count("inputs")
    places = "places:\n  P0: {tokens: 1}\n" + "".join(f"  P{i}: {{}}\n" for i in range(1, n + 1))
    note = f"a chain net of {n:,} places and transitions"
    return _validate(inp, "yaml_many_nodes", trans + places, note)


def yaml_max_valid(inp: Inputs) -> Case:
    """The largest net a skill file may hold (MAX_NODES places, MAX_NODES - 1 transitions),
    each transition with a three-level condition: accepted."""
    from compskill.petri._schema import MAX_NODES

    lines = [_SKILL_HEAD, "state: [x, y]\ncontrol: [u]\nplaces:\n  P0: {tokens: 1}\n"]
    lines += [f"  P{i}: {{}}\n" for i in range(1, MAX_NODES - 1)]
    lines.append(f"  P{MAX_NODES - 1}: {{role: success}}\ntransitions:\n")
    cond = (
        "{kind: all, of: [{kind: above, var: x, value: 0.5}, "
        "{kind: not, of: {kind: below, var: y, value: -1.0}}]}"
    )
    lines += [
        f"  t{i}: {{inputs: [P{i}], outputs: [P{i + 1}], condition: {cond}}}\n"
        for i in range(MAX_NODES - 1)
    ]
    note = f"{MAX_NODES:,} places, {MAX_NODES - 1:,} transitions with conditions"
    return _validate(inp, "yaml_max_valid", "".join(lines), note, expect="accept")


def yaml_deep_allowed(inp: Inputs) -> Case:
    """Many flow lists nested 58 deep (under MAX_YAML_DEPTH): ~50 nodes a 100 bytes."""
    item = "[" * 58 + "1" + "]" * 58
    text = _fill(_SKILL_HEAD + "audit: [", lambda i: item + ", ", item + "]\n", inp.size)
    return _validate(inp, "yaml_deep_allowed", text, "flow lists 58 deep, side by side")


def yaml_deep_block(inp: Inputs) -> Case:
    """Block mappings nested 60 deep (indentation, no brackets), repeated."""
    block = "".join("  " * (d + 1) + f"k{d}:\n" for d in range(59)) + "  " * 60 + "k59: 1\n"
    text = _fill(_SKILL_HEAD + "extra:\n", lambda i: f"  r{i}:\n" + block, "", inp.size)
    return _validate(inp, "yaml_deep_block", text, "block mappings 60 deep, repeated")


def yaml_alias_bomb(inp: Inputs) -> Case:
    lines = [_SKILL_HEAD, "l0: &l0 [x, x, x, x, x, x, x, x, x]\n"]
    for level in range(1, 12):
        refs = ", ".join([f"*l{level - 1}"] * 9)
        lines.append(f"l{level}: &l{level} [{refs}]\n")
    lines.append("description: *l11\n")
    return _validate(inp, "yaml_alias_bomb", "".join(lines), "9 aliases a level, 12 levels")


def yaml_random_bytes(inp: Inputs) -> Case:
    data = np.random.default_rng(17).bytes(inp.size)
    return _validate(inp, "yaml_random_bytes", data, "random bytes (not UTF-8)")


def yaml_random_text(inp: Inputs) -> Case:
    """Random printable ASCII with YAML's indicators and newlines (UTF-8, so it is parsed)."""
    alphabet = np.frombuffer(b"abcxyz019 -:,[]{}#&*!|>'\"%@`?\n\n\n", np.uint8)
    data = alphabet[np.random.default_rng(18).integers(0, alphabet.size, inp.size)].tobytes()
    return _validate(inp, "yaml_random_text", data, "random YAML punctuation and letters")


# -- PNML: ``compskill net import FILE -o OUT`` -------------------------------------------------
_PNML_HEAD = (
    '<?xml version="1.0" encoding="UTF-8"?>\n'
    '<pnml xmlns="http://www.pnml.org/version-2009/grammar/pnml">\n'
    '<net id="hostile" type="http://www.pnml.org/version-2009/grammar/ptnet"><page id="p">\n'
)
_PNML_TAIL = "</page></net></pnml>\n"


def _import(inp: Inputs, name: str, text: str | bytes, note: str, expect: str = "refuse") -> Case:
    path, out = inp.path(f"{name}.pnml"), inp.path(f"{name}.out.yaml")
    size = _write(path, text)
    argv = ["net", "import", str(path), "-o", str(out)]
    return Case(name, "PNML", argv, size, expect, [str(out)], note)


def _chain_unit(i: int) -> str:
    marking = "<initialMarking><text>1</text></initialMarking>" if i == 0 else ""
    return (
        f'<place id="p{i}"><name><text>p{i}</text></name>{marking}</place>\n'
        f'<transition id="t{i}"><name><text>t{i}</text></name></transition>\n'
        f'<arc id="a{i}" source="p{i}" target="t{i}"/>\n'
        f'<arc id="b{i}" source="t{i}" target="p{i + 1}"/>\n'
    )


def _chain(n: int) -> str:
    end = f'<place id="p{n}"><name><text>p{n}</text></name></place>\n'
    return _PNML_HEAD + "".join(_chain_unit(i) for i in range(n)) + end + _PNML_TAIL


def pnml_chain_20000(inp: Inputs) -> Case:
    return _import(inp, "pnml_chain_20000", _chain(20_000), "issue 17's chain of 20,000 places")


def pnml_chain_full(inp: Inputs) -> Case:
    n = int(0.98 * 20_000 * inp.size / len(_chain(20_000)))
    return _import(inp, "pnml_chain_full", _chain(n), f"the same chain, {n:,} places")


def pnml_many_arcs(inp: Inputs) -> Case:
    head = (
        _PNML_HEAD + '<place id="P0"><initialMarking><text>1</text></initialMarking></place>\n'
        '<place id="P1"/>\n<transition id="T0"/>\n<arc id="out" source="T0" target="P1"/>\n'
    )
    text = _fill(
        head, lambda i: f'<arc id="a{i}" source="P0" target="T0"/>\n', _PNML_TAIL, inp.size
    )
    return _import(inp, "pnml_many_arcs", text, "one place, one transition, ~0.2 M arcs", "either")


def pnml_entity_bomb(inp: Inputs) -> Case:
    ents = ['<!ENTITY e0 "lollollollollollollollollollol">']
    ents += [f'<!ENTITY e{k} "{f"&e{k - 1};" * 10}">' for k in range(1, 10)]
    text = (
        '<?xml version="1.0"?>\n<!DOCTYPE pnml [\n' + "\n".join(ents) + "\n]>\n"
        '<pnml><net id="n" type="x"><page id="p"><place id="P"><name><text>&e9;</text>'
        "</name></place></page></net></pnml>\n"
    )
    return _import(inp, "pnml_entity_bomb", text, "billion laughs: 10 entities, 10 a level")


def pnml_external_entity(inp: Inputs) -> Case:
    text = (
        '<?xml version="1.0"?>\n<!DOCTYPE pnml [<!ENTITY z SYSTEM "file:///dev/zero">]>\n'
        '<pnml><net id="n" type="x"><page id="p"><place id="P"><name><text>&z;</text>'
        "</name></place></page></net></pnml>\n"
    )
    return _import(inp, "pnml_external_entity", text, "an external entity on /dev/zero")


def pnml_deep_xml(inp: Inputs) -> Case:
    depth = (inp.size - len(_PNML_HEAD) - len(_PNML_TAIL)) // 8
    text = _PNML_HEAD + "<g><g>" * (depth // 2) + "</g></g>" * (depth // 2) + _PNML_TAIL
    return _import(inp, "pnml_deep_xml", text, f"elements nested {depth:,} deep")


def pnml_many_elements(inp: Inputs) -> Case:
    """A valid net followed by millions of empty elements (``<g/>``, 4 bytes each)."""
    head = _chain(3).removesuffix(_PNML_TAIL)
    n = (inp.size - len(head) - len(_PNML_TAIL)) // 4
    text = head + "<g/>" * n + _PNML_TAIL
    return _import(inp, "pnml_many_elements", text, f"{n:,} empty elements beside the net")


def pnml_random_bytes(inp: Inputs) -> Case:
    data = np.random.default_rng(19).bytes(inp.size)
    return _import(inp, "pnml_random_bytes", data, "random bytes")


# -- HDF5 demonstrations: ``compskill learn SKILL FILE`` ---------------------------------------
def _learn(inp: Inputs, name: str, path: Path, note: str, expect: str = "refuse") -> Case:
    run, cheap = inp.path(f"{name}.run"), inp.path("cheap_learner.yaml")
    cheap.write_text(CHEAP_CONFIG)
    argv = ["learn", "pendulum_swingup", str(path), "-o", str(run), *_LEARN]
    argv += ["--config", str(cheap)]
    return Case(name, "HDF5", argv, path.stat().st_size, expect, [str(run)], note)


def _demo_set(src: Path):
    from compskill.data.demos import load_demos

    return load_demos(src)


def h5_recorded(inp: Inputs) -> Case:
    n = len(_demo_set(inp.recorded))
    return _learn(inp, "h5_recorded", inp.recorded, f"{n} recorded demonstrations", "accept")


def _replace(demo, **changes):
    from dataclasses import replace

    return replace(demo, **changes)


def h5_long_demos(inp: Inputs) -> Case:
    """Four demonstrations, each ten recorded ones end to end (valid, ~40,000 steps each)."""
    from compskill.data.demos import DemoSet

    src = _demo_set(inp.recorded)
    out = []
    for k in range(4):
        parts = [src[(10 * k + j) % len(src)] for j in range(10)]
        t0, times = 0.0, []
        for d in parts:
            times.append(d.times - d.times[0] + t0)
            t0 = times[-1][-1] + 1e-3
        out.append(
            _replace(
                parts[-1],
                times=np.concatenate(times),
                states=np.concatenate([d.states for d in parts]),
                controls=np.concatenate([d.controls for d in parts]),
                transition=np.concatenate([d.transition for d in parts]),
                extras={
                    key: np.concatenate([d.extras[key] for d in parts]) for key in parts[0].extras
                },
                seed=10_000 + k,
            )
        )
    path = inp.path("h5_long_demos.h5")
    DemoSet(src.task, src.state_names, src.control_names, src.transition_names, out).save(path)
    steps = sum(d.n_steps for d in out)
    return _learn(inp, "h5_long_demos", path, f"4 demonstrations, {steps:,} steps", "accept")


def _tiny_demos(path: Path, src, n: int) -> None:
    """``n`` demonstrations of 3 steps each (the first steps of ``src``'s, labels kept),
    written group by group with h5py (DemoSet.save refuses more than MAX_DEMOS)."""
    with h5py.File(path, "w") as f:
        _demo_file_head(f)
        for i in range(n):
            d = src[i % len(src)]
            g = f.create_group(f"demo_{i:05d}")
            for name in ("times", "states", "controls", "transition"):
                g.create_dataset(name, data=getattr(d, name)[:3])
            g.attrs["success"], g.attrs["score"], g.attrs["seed"] = d.success, d.score, i


def h5_many_tiny(inp: Inputs) -> Case:
    """As many 3-step demonstrations as fit the size: far over MAX_DEMOS."""
    src = _demo_set(inp.recorded)
    path = inp.path("h5_many_tiny.h5")
    _tiny_demos(path, src, 100)
    n = int(0.97 * inp.size / (path.stat().st_size / 100))
    _tiny_demos(path, src, n)
    return _learn(inp, "h5_many_tiny", path, f"{n:,} demonstrations of 3 steps")


def h5_max_demos(inp: Inputs) -> Case:
    """MAX_DEMOS demonstrations of 3 steps: the most a file may hold, accepted."""
    from compskill.data.demos import MAX_DEMOS

    path = inp.path("h5_max_demos.h5")
    _tiny_demos(path, _demo_set(inp.recorded), MAX_DEMOS)
    note = f"{MAX_DEMOS} demonstrations of 3 steps (MAX_DEMOS)"
    return _learn(inp, "h5_max_demos", path, note, "either")


def _demo_file_head(f: h5py.File) -> None:
    f.attrs["format"] = "compskill-demos"
    f.attrs["format_version"] = 1
    f.attrs["task"] = "pendulum"
    f.attrs["state_names"] = json.dumps(
        ["cart_pos", "cart_vel", "pole_cos", "pole_sin", "pole_vel", "effort"]
    )
    f.attrs["control_names"] = json.dumps(["force"])
    f.attrs["transition_names"] = json.dumps(["t0", "t1", "t2", "t3", "t4", "t5"])


def _zero_chunks(g: h5py.Group, name: str, rows: int, cols: int | None, chunk_rows: int) -> None:
    """A gzip'd dataset of ``rows`` rows of zeros whose every chunk is the same compressed bytes
    (written directly, so making a 10 GB dataset takes a fraction of a second)."""
    shape = (rows,) if cols is None else (rows, cols)
    chunks = (chunk_rows,) if cols is None else (chunk_rows, cols)
    dtype = np.int16 if name == "transition" else np.float64
    ds = g.create_dataset(name, shape=shape, dtype=dtype, chunks=chunks, compression="gzip")
    raw = np.zeros(chunks, dtype).tobytes()
    packed = zlib.compress(raw, 9)
    for start in range(0, rows, chunk_rows):
        ds.id.write_direct_chunk((start,) if cols is None else (start, 0), packed)


def h5_gzip_bomb(inp: Inputs) -> Case:
    """A demonstration whose datasets are gzip'd zeros: ~size bytes on disk, ~1,000x that read."""
    path = inp.path("h5_gzip_bomb.h5")
    chunk_rows = 1 << 16  # 3 MiB of states a chunk, ~3 KiB compressed
    # the bytes of one chunk of each dataset (times, states, controls, transition), deflated
    per_chunk = sum(len(zlib.compress(bytes(chunk_rows * w), 9)) for w in (8, 48, 8, 2))
    rows = chunk_rows * max(1, int(0.9 * inp.size / per_chunk))
    with h5py.File(path, "w") as f:
        _demo_file_head(f)
        g = f.create_group("demo_00000")
        g.attrs["success"], g.attrs["score"] = True, 1.0
        _zero_chunks(g, "times", rows, None, chunk_rows)
        _zero_chunks(g, "states", rows, 6, chunk_rows)
        _zero_chunks(g, "controls", rows, 1, chunk_rows)
        _zero_chunks(g, "transition", rows, None, chunk_rows)
    gib = rows * (8 + 48 + 8 + 2) / 2**30
    return _learn(inp, "h5_gzip_bomb", path, f"{rows:,} rows of zeros, {gib:.1f} GiB read")


def h5_at_limit(inp: Inputs) -> Case:
    """Valid demonstrations (times increasing, piecewise constant states) whose datasets hold
    just under MAX_DEMO_BYTES once decompressed: with shuffle and gzip, about 1 MB on disk."""
    from compskill.data.demos import MAX_DEMO_BYTES

    path = inp.path("h5_at_limit.h5")
    n_demos, row = 8, 8 + 48 + 8 + 2
    n = int(0.98 * MAX_DEMO_BYTES / row / n_demos)
    packed = {"chunks": True, "shuffle": True, "compression": "gzip", "compression_opts": 9}
    with h5py.File(path, "w") as f:
        _demo_file_head(f)
        for k in range(n_demos):
            g = f.create_group(f"demo_{k:05d}")
            g.attrs["success"], g.attrs["score"] = bool(k % 2), 0.5
            levels = np.random.default_rng(k).normal(size=(n // 1000 + 1, 6))
            states = np.repeat(levels, 1000, axis=0)[:n]
            g.create_dataset("times", data=np.arange(n) * 1e-3, **packed)
            g.create_dataset("states", data=states, **packed)
            g.create_dataset("controls", data=states[:, :1].copy(), **packed)
            phase = np.where(np.arange(n) < n // 2, 1, 2).astype(np.int16)
            g.create_dataset("transition", data=phase, **packed)
    mib = n * n_demos * row / 2**20
    note = (
        f"{n_demos} x {n:,} valid steps, {mib:.0f} MiB read (MAX_DEMO_BYTES {MAX_DEMO_BYTES >> 20})"
    )
    return _learn(inp, "h5_at_limit", path, note, "either")


def h5_declared_huge(inp: Inputs) -> Case:
    """Datasets declared with 10^9 rows but never written: a tiny file that reads as 66 GB."""
    path = inp.path("h5_declared_huge.h5")
    rows = 10**9
    with h5py.File(path, "w") as f:
        _demo_file_head(f)
        g = f.create_group("demo_00000")
        g.attrs["success"], g.attrs["score"] = True, 1.0
        for name, cols, dtype in (
            ("times", None, np.float64),
            ("states", 6, np.float64),
            ("controls", 1, np.float64),
            ("transition", None, np.int16),
        ):
            shape = (rows,) if cols is None else (rows, cols)
            g.create_dataset(name, shape=shape, dtype=dtype, chunks=True)
    return _learn(inp, "h5_declared_huge", path, "10^9 rows declared, none stored")


def h5_deep_json_attr(inp: Inputs) -> Case:
    """The ``state_names`` attribute: a JSON list nested ~size/2 deep."""
    path = inp.path("h5_deep_json_attr.h5")
    depth = min(inp.size // 2 - 4096, 4_000_000)
    with h5py.File(path, "w", libver="latest") as f:
        _demo_file_head(f)
        f.attrs["state_names"] = "[" * depth + "]" * depth
    return _learn(inp, "h5_deep_json_attr", path, f"a JSON attribute nested {depth:,} deep")


def h5_huge_json_attr(inp: Inputs) -> Case:
    """A demonstration's ``metadata`` attribute: a JSON object of ~size bytes of numbers."""
    from compskill.data.demos import DemoSet

    src = _demo_set(inp.demos)
    path = inp.path("h5_huge_json_attr.h5")
    ds = DemoSet(src.task, src.state_names, src.control_names, src.transition_names, src.demos)
    ds.save(path)
    pad = (inp.size - path.stat().st_size) // 2 - 4096  # the file stays within the size
    with h5py.File(path, "a", libver="latest") as f:
        f["demo_00000"].attrs["metadata"] = '{"x": [' + "0," * pad + "0]}"
    note = f"a metadata attribute of {2 * pad / 2**20:.1f} MiB"
    return _learn(inp, "h5_huge_json_attr", path, note, "either")


def h5_random_bytes(inp: Inputs) -> Case:
    path = inp.path("h5_random_bytes.h5")
    _write(path, np.random.default_rng(20).bytes(inp.size))
    return _learn(inp, "h5_random_bytes", path, "random bytes")


# -- CSV captures: ``compskill filter FILE -o OUT`` --------------------------------------------
def _filter(
    inp: Inputs, name: str, text: str | bytes, rates: tuple[str, str], note: str, expect: str
) -> Case:
    path, out = inp.path(f"{name}.csv"), inp.path(f"{name}.out.csv")
    size = _write(path, text)
    argv = ["filter", str(path), "-o", str(out), "--rate-in", rates[0], "--rate-out", rates[1]]
    return Case(name, "CSV", [*argv, "--delay", "0.02"], size, expect, [str(out)], note)


def _capture(size: int, channels: int, rate: float, seed: int) -> tuple[str, int]:
    rng = np.random.default_rng(seed)
    header = "t," + ",".join(f"c{j}" for j in range(channels)) + "\n"
    row_bytes = 10 + 10 * channels
    n = (size - len(header)) // row_bytes
    t = np.arange(n) / rate
    y = np.cumsum(rng.normal(0.0, 1e-3, (n, channels)), axis=0)
    body = "\n".join(
        f"{ti:9.3f}," + ",".join(f"{v:9.5f}" for v in row) for ti, row in zip(t, y, strict=True)
    )
    return header + body + "\n", n


def csv_capture(inp: Inputs) -> Case:
    """A valid capture; its output of 17 columns is refused by default above 1 M numbers."""
    text, n = _capture(inp.size, 8, 100.0, 21)
    note = f"{n:,} samples of 8 channels at 100 Hz, out at 100 Hz"
    return _filter(inp, "csv_capture", text, ("100", "100"), note, "either")


def csv_capture_small(inp: Inputs) -> Case:
    """A valid capture whose output is just within ``compskill filter``'s default bound."""
    text, n = _capture(min(inp.size, 5 * 2**20), 8, 100.0, 23)
    note = f"{n:,} samples of 8 channels at 100 Hz, out at 100 Hz"
    return _filter(inp, "csv_capture_small", text, ("100", "100"), note, "accept")


def csv_narrow_large(inp: Inputs) -> Case:
    """``csv_narrow`` with ``--large``: the user asks for its 1.6 M numbers."""
    text, n = _capture(inp.size, 1, 1000.0, 22)
    note = f"{n:,} samples of 1 channel, --large"
    case = _filter(inp, "csv_narrow_large", text, ("1000", "1000"), note, "accept")
    case.argv.append("--large")
    return case


def csv_capture_1khz(inp: Inputs) -> Case:
    """The same capture at the default output rate (1 kHz): 10x the rows of the input."""
    text, n = _capture(inp.size, 8, 100.0, 21)
    note = f"{n:,} samples of 8 channels at 100 Hz, out at 1 kHz"
    return _filter(inp, "csv_capture_1khz", text, ("100", "1000"), note, "either")


def csv_narrow(inp: Inputs) -> Case:
    text, n = _capture(inp.size, 1, 1000.0, 22)
    return _filter(
        inp, "csv_narrow", text, ("1000", "1000"), f"{n:,} samples of 1 channel", "either"
    )


def csv_wide(inp: Inputs) -> Case:
    m = (inp.size // 2 - 16) // 9
    header = "t," + ",".join(f"c{j:06d}" for j in range(m)) + "\n"
    row = "0.0," + ",".join("0.00001"[:7] for _ in range(m)) + "\n"
    text = header + row
    return _filter(inp, "csv_wide", text, ("100", "100"), f"one sample of {m:,} channels", "either")


def csv_long_cell(inp: Inputs) -> Case:
    text = "t,a\n0.0," + "1" * (inp.size - 16) + "\n"
    return _filter(inp, "csv_long_cell", text, ("100", "100"), "a cell of ~10 M digits", "refuse")


def csv_random_bytes(inp: Inputs) -> Case:
    data = np.random.default_rng(23).bytes(inp.size)
    return _filter(inp, "csv_random_bytes", data, ("100", "100"), "random bytes", "refuse")


# -- run folders: ``compskill run RUN`` and ``compskill learn --resume RUN`` --------------------
def _run_copy(inp: Inputs, name: str) -> Path:
    run = inp.path(f"{name}.run")
    shutil.copytree(inp.run, run)
    return run


def _latest_checkpoint(run: Path) -> Path:
    return run / "checkpoints" / json.loads((run / "checkpoint.json").read_text())["folder"]


def _deep_json(size: int) -> str:
    depth = size // 2 - 8
    return "[" * depth + "]" * depth


def _huge_array_json(base: dict, size: int) -> str:
    text = json.dumps(base)
    pad = (size - len(text) - 16) // 2
    return text[:-1] + ', "hostile": [' + "0," * pad + "0]}"


_RUN_COMMANDS = {
    "run": ["run", "{run}", "--trials", "1", "--no-baseline", "--workers", "1", "--no-progress"],
    "resume": ["learn", "--resume", "{run}", "--workers", "1", "--no-progress"],
    "report": ["report", "{run}", "--no-video"],
}


def _run_case(inp: Inputs, name: str, target: str, text: str, command: str, note: str) -> Case:
    """A copy of the valid run folder with ``target`` (a path in it, or ``state``: the latest
    checkpoint's state.json) replaced by ``text``, given to ``command`` (see _RUN_COMMANDS)."""
    run = _run_copy(inp, name)
    where = _latest_checkpoint(run) / "state.json" if target == "state" else run / target
    size = _write(where, text)
    argv = [a.replace("{run}", str(run)) for a in _RUN_COMMANDS[command]]
    return Case(name, "run folder", argv, size, "refuse", note=note)


def run_config_huge(inp: Inputs) -> Case:
    base = json.loads((inp.run / "config.json").read_text())
    text = _huge_array_json(base, inp.size)
    case = _run_case(inp, "run_config_huge", "config.json", text, "run", "config.json + array")
    case.expect = "either"
    return case


def resume_state_huge(inp: Inputs) -> Case:
    base = json.loads((_latest_checkpoint(inp.run) / "state.json").read_text())
    text = _huge_array_json(base, inp.size)
    case = _run_case(inp, "resume_state_huge", "state", text, "resume", "state.json + array")
    case.expect = "either"
    return case


def resume_state_records(inp: Inputs) -> Case:
    """state.json whose lists of the learner's state (records, weights, ...) share the size
    in zeros."""
    base = json.loads((_latest_checkpoint(inp.run) / "state.json").read_text())
    state = base["state"]
    lists = [k for k, v in state.items() if isinstance(v, list)]
    per = inp.size // (2 * len(lists)) - 8
    for k in lists:
        state[k] = [0] * per
    text = json.dumps(base, separators=(",", ":"))
    note = f"state.json: {', '.join(lists)}: {per:,} zeros each"
    return _run_case(inp, "resume_state_records", "state", text, "resume", note)


def _npz_declared(path: Path, shape: tuple[int, ...]) -> int:
    """An ``.npz`` whose arrays' headers declare ``shape`` (float64) with no data after them."""
    header = f"{{'descr': '<f8', 'fortran_order': False, 'shape': {shape}, }}"
    header += " " * (-(len(header) + 11) % 64) + "\n"
    npy = b"\x93NUMPY\x01\x00" + len(header).to_bytes(2, "little") + header.encode("latin1")
    with np.load(path) as z:
        names = list(z.files)
    with zipfile.ZipFile(path, "w") as zf:
        for n in names:
            zf.writestr(f"{n}.npy", npy)
    return path.stat().st_size


def _deep_json_case(name: str, target: str, command: str) -> Callable[[Inputs], Case]:
    """A run folder whose ``target`` file is a JSON list nested ``size / 2`` deep."""

    def make(inp: Inputs) -> Case:
        note = f"{target}: lists nested {inp.size // 2:,} deep"
        return _run_case(inp, name, target, _deep_json(inp.size), command, note)

    make.__name__ = name
    return make


def _npz_case(name: str, member: str) -> Callable[[Inputs], Case]:
    """A run folder whose ``member`` (.npz, under ``skill/``) declares 2^34 float64 in every
    array's header and holds none of them."""

    def make(inp: Inputs) -> Case:
        run = _run_copy(inp, name)
        path = sorted((run / "skill").glob(member))[0]
        size = _npz_declared(path, (2**34,))
        argv = ["run", str(run), "--trials", "1", "--no-baseline", "--workers", "1"]
        note = f"{path.name}: every array declares 2^34 float64 (128 GiB), holds none"
        return Case(name, "run folder", [*argv, "--no-progress"], size, "refuse", note=note)

    make.__name__ = name
    return make


# -- the learner's --config YAML ---------------------------------------------------------------
def _learn_config(inp: Inputs, name: str, text: str, note: str) -> Case:
    path, run = inp.path(f"{name}.yaml"), inp.path(f"{name}.run")
    size = _write(path, text)
    argv = ["learn", "pendulum_swingup", str(inp.demos), "-o", str(run), "--config", str(path)]
    return Case(name, "config YAML", [*argv, *_LEARN], size, "refuse", [str(run)], note)


def config_alias_bomb(inp: Inputs) -> Case:
    """The bomb inside a known setting, so that the setting's error message shows it."""
    lines = ["practice: {max_trials: 0}\nseed:\n  - &l0 [x, x, x, x, x, x, x, x, x]\n"]
    for level in range(1, 12):
        lines.append(f"  - &l{level} [{', '.join([f'*l{level - 1}'] * 9)}]\n")
    return _learn_config(
        inp, "config_alias_bomb", "".join(lines), "seed: 9 aliases a level, 12 levels"
    )


def config_flat_list(inp: Inputs) -> Case:
    text = _fill("practice: {max_trials: 0}\nseed:\n", lambda i: f"- {i}\n", "", inp.size)
    return _learn_config(inp, "config_flat_list", text, "seed: a block list of ~1 M numbers")


GENERATORS: list[Callable[[Inputs], Case]] = [
    yaml_flat_list,
    yaml_flow_list,
    yaml_huge_mapping,
    yaml_long_string,
    yaml_many_nodes,
    yaml_max_valid,
    yaml_deep_allowed,
    yaml_deep_block,
    yaml_alias_bomb,
    yaml_random_bytes,
    yaml_random_text,
    pnml_chain_20000,
    pnml_chain_full,
    pnml_many_arcs,
    pnml_entity_bomb,
    pnml_external_entity,
    pnml_deep_xml,
    pnml_many_elements,
    pnml_random_bytes,
    h5_recorded,
    h5_long_demos,
    h5_many_tiny,
    h5_max_demos,
    h5_gzip_bomb,
    h5_at_limit,
    h5_declared_huge,
    h5_deep_json_attr,
    h5_huge_json_attr,
    h5_random_bytes,
    csv_capture,
    csv_capture_small,
    csv_capture_1khz,
    csv_narrow,
    csv_narrow_large,
    csv_wide,
    csv_long_cell,
    csv_random_bytes,
    _deep_json_case("run_config_deep", "config.json", "run"),
    _deep_json_case("run_learned_json_deep", "skill/learned.json", "run"),
    _deep_json_case("run_critic_json_deep", "skill/critic.json", "run"),
    _deep_json_case("resume_config_deep", "config.json", "resume"),
    _deep_json_case("resume_state_deep", "state", "resume"),
    _deep_json_case("run_summary_deep", "summary.json", "run"),
    _deep_json_case("report_summary_deep", "summary.json", "report"),
    _deep_json_case("report_trials_deep", "trials.jsonl", "report"),
    _deep_json_case("report_evaluation_deep", "evaluation.jsonl", "report"),
    run_config_huge,
    resume_state_huge,
    resume_state_records,
    _npz_case("run_policy_npz", "policies/*.npz"),
    _npz_case("run_critic_npz", "critic.npz"),
    config_alias_bomb,
    config_flat_list,
]
