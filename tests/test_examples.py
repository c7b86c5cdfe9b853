"""Every example script imports and describes itself: its `main()` with `--help` on the command
line prints its usage and exits 0. (A name moved between modules once broke an example's import while every test passed.)"""

import importlib.util

import pytest

from tactile_drake.base.paths import examples_dir

SCRIPTS = sorted(examples_dir().glob("*.py"))


def test_the_examples_are_found():
    assert {p.name for p in SCRIPTS} >= {"tactile_avoidance.py", "minimum_impedance.py", "extended_impedance.py"}


@pytest.mark.parametrize("path", SCRIPTS, ids=lambda p: p.name)
def test_an_example_imports_and_prints_its_usage(path, capsys, monkeypatch):
    monkeypatch.syspath_prepend(str(path.parent))  # as `python examples/x.py` has it: some import a sibling
    spec = importlib.util.spec_from_file_location(f"example_{path.stem}", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    monkeypatch.setattr("sys.argv", [str(path), "--help"])
    with pytest.raises(SystemExit) as exit_info:
        module.main()
    assert exit_info.value.code == 0
    assert "usage" in capsys.readouterr().out
