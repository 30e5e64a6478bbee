"""Without pyarrow or ray the error names the extra that installs it."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

from graspqp import cli
from graspqp.dataset import EngineOptions, ExtraNotInstalled, run_dataset


@pytest.mark.parametrize("module, extra", [("pyarrow.parquet", "dataset"), ("ray", "ray")])
def test_a_missing_extra_is_named(monkeypatch: pytest.MonkeyPatch, tmp_path: Path, module: str, extra: str) -> None:
    monkeypatch.setitem(sys.modules, module, None)  # makes `import module` raise ImportError
    with pytest.raises(ExtraNotInstalled, match=rf"pip install 'graspqp\[{extra}\]'") as raised:
        run_dataset(["sphere:0.05"], tmp_path / "data", options=EngineOptions(engine="ray"))
    assert raised.value.extra == extra
    assert not (tmp_path / "data").exists()  # refused before writing anything


def test_the_command_says_which_extra_to_install(monkeypatch: pytest.MonkeyPatch, tmp_path: Path, capsys) -> None:
    monkeypatch.setitem(sys.modules, "ray", None)
    code = cli.main(["dataset", "sphere:0.05", "--out", str(tmp_path / "data"), "--engine", "ray"])
    assert code == cli.EXIT_USAGE
    assert "pip install 'graspqp[ray]'" in capsys.readouterr().err
