"""The package's layering: generic layers import no task; ``import compskill`` is light."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pytest

PKG = Path(__file__).parents[1] / "src" / "compskill"
#: The layers of the method, which know no task (docs/design.md).
GENERIC = ("petri", "gp", "evaluation", "filtering", "sensing", "learning", "runtime", "data")
GENERIC_MODULES = ("parallel.py", "video.py", "_io.py", "_validation.py", "_ray.py", "__init__.py")


def _imports(path: Path) -> list[tuple[int, str]]:
    tree = ast.parse(path.read_text(), filename=str(path))
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found += [(node.lineno, a.name) for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            found.append((node.lineno, node.module))
    return found


def _generic_files() -> list[Path]:
    files = [p for layer in GENERIC if (PKG / layer).is_dir() for p in (PKG / layer).rglob("*.py")]
    return files + [PKG / m for m in GENERIC_MODULES if (PKG / m).is_file()]


def test_generic_layers_import_no_task():
    bad = [
        f"{p.relative_to(PKG)}:{line}: {name}"
        for p in _generic_files()
        for line, name in _imports(p)
        if name == "compskill.tasks" or name.startswith("compskill.tasks.")
    ]
    assert bad == [], "generic modules import a task:\n" + "\n".join(bad)


def test_the_import_walk_sees_a_violation(tmp_path):
    bad = tmp_path / "bad.py"
    bad.write_text("def f():\n    from compskill.tasks.nunchaku import env\n")
    assert _imports(bad) == [(2, "compskill.tasks.nunchaku")]


def _python(code: str) -> str:
    proc = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=120, check=False
    )
    assert proc.returncode == 0, proc.stderr
    return proc.stdout


def test_import_compskill_loads_neither_mujoco_nor_gymnasium():
    out = _python(
        "import sys, compskill; print(sorted(m for m in ('mujoco', 'gymnasium', 'numpy') "
        "if m in sys.modules))"
    )
    assert out.strip() == "[]"


@pytest.mark.parametrize("order", ["compskill first", "gymnasium first"])
def test_gymnasium_ids_are_registered_whichever_is_imported_first(order):
    imports = (
        "import compskill, gymnasium"
        if order == "compskill first"
        else ("import gymnasium, compskill")
    )
    out = _python(
        f"{imports}; import sys; from gymnasium.envs.registration import registry; "
        "print('compskill/PendulumSwingUp-v0' in registry, 'compskill/NunchakuFlip-v0' in "
        "registry, 'mujoco' in sys.modules)"
    )
    assert out.split() == ["True", "True", "False"]


def test_import_compskill_learning_does_not_load_mujoco():
    out = _python("import sys, compskill.learning; print('mujoco' in sys.modules)")
    assert out.strip() == "False"


def test_python_dash_m_compskill_runs_the_command():
    proc = subprocess.run(
        [sys.executable, "-m", "compskill", "--version"], capture_output=True, text=True, timeout=60
    )
    assert proc.returncode == 0 and proc.stdout.startswith("compskill ")
