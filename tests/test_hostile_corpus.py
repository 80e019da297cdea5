"""The hostile-input corpus (tests/hostile/, issue 17): every input is refused by the command
it is fed to with exit 2, a message naming the file and the problem, no traceback, and
nothing written or changed."""

from __future__ import annotations

import hashlib
import importlib.util
import shutil
from pathlib import Path

import pytest
import yaml

from compskill.cli import main

CORPUS = Path(__file__).resolve().parent / "hostile"
MANIFEST = yaml.safe_load((CORPUS / "cases.yaml").read_text())["cases"]
#: Fields of a manifest entry, and those it must have.
FIELDS = {"id", "input", "argv", "exit", "message", "output", "support", "xfail"}
REQUIRED = {"id", "input", "argv", "exit", "message"}


def _load_generator():
    spec = importlib.util.spec_from_file_location("make_corpus", CORPUS / "make_corpus.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _snapshot(folder: Path) -> dict[str, tuple[int, int, str]]:
    """Every path under ``folder``: its size, modification time and content hash."""
    out = {}
    for path in sorted(folder.rglob("*")):
        st = path.stat()
        digest = hashlib.sha256(path.read_bytes()).hexdigest() if path.is_file() else "dir"
        out[path.relative_to(folder).as_posix()] = (st.st_size, st.st_mtime_ns, digest)
    return out


def _copy_in(rel: str, folder: Path) -> str:
    source, target = CORPUS / rel, folder / Path(rel).name
    if source.is_dir():
        shutil.copytree(source, target)
    else:
        shutil.copyfile(source, target)
    return target.name


def _params() -> list:
    return [
        pytest.param(
            case,
            id=case["id"],
            marks=[pytest.mark.xfail(strict=True, reason=case["xfail"])] if "xfail" in case else [],
        )
        for case in MANIFEST
    ]


@pytest.mark.parametrize("case", _params())
def test_a_hostile_input_is_refused_cleanly(case, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    name = _copy_in(case["input"], tmp_path)
    for rel in case.get("support", []):
        _copy_in(rel, tmp_path)
    argv = [a.replace("{input}", name) for a in case["argv"]]
    before = _snapshot(tmp_path)
    try:
        code = main(argv)
    except SystemExit as exc:  # argparse's usage errors
        code = exc.code
    out, err = capsys.readouterr()
    assert "Traceback" not in out + err
    assert code == case["exit"], err
    for fragment in [name, *case["message"]]:
        assert fragment in err, f"{fragment!r} not in stderr:\n{err}"
    assert _snapshot(tmp_path) == before, "the command wrote or changed a file"
    if "output" in case:
        assert not (tmp_path / case["output"].replace("{input}", name)).exists()


def test_the_manifest_and_the_files_agree():
    assert len(MANIFEST) >= 120
    ids = [case["id"] for case in MANIFEST]
    assert len(set(ids)) == len(ids), "a case id is used twice"
    used: set[Path] = set()
    for case in MANIFEST:
        assert REQUIRED <= set(case) <= FIELDS, case["id"]
        assert case["exit"] == 2, f"{case['id']}: bad input exits 2"
        assert any("{input}" in a for a in case["argv"]), f"{case['id']}: no {{input}} in argv"
        for rel in [case["input"], *case.get("support", [])]:
            path = CORPUS / rel
            assert path.exists(), f"{case['id']}: {rel} is missing"
            used |= {path, *path.rglob("*")} if path.is_dir() else {path}
    not_inputs = {CORPUS / n for n in _load_generator().NOT_INPUTS}
    files = {p for p in CORPUS.rglob("*") if p.is_file() and p not in not_inputs}
    assert files - used == set(), "files that no case uses"
    kinds = {case["input"].split("/")[0] for case in MANIFEST}
    assert {"skill", "pnml", "hdf5", "csv"} <= kinds
    assert sum(p.stat().st_size for p in files) < 800_000, "keep the corpus small"


def test_the_committed_corpus_is_what_the_generator_writes(tmp_path):
    gen = _load_generator()
    shutil.copyfile(CORPUS / "cases.yaml", tmp_path / "cases.yaml")  # its hand-added entries
    gen.write(tmp_path)
    made = {p.relative_to(tmp_path) for p in tmp_path.rglob("*") if p.is_file()}
    assert made, "the generator wrote nothing"
    for rel in sorted(made):
        assert (CORPUS / rel).read_bytes() == (tmp_path / rel).read_bytes(), (
            f"{rel} differs from what make_corpus.py writes: run python {gen.__file__}"
        )
