"""Every study runs in its fast mode (smoke test of the public API the studies use)."""
import importlib.util
from pathlib import Path

import pytest

STUDIES = sorted((Path(__file__).parents[1] / "studies").glob("*.py"))


@pytest.mark.parametrize("path", STUDIES, ids=[p.stem for p in STUDIES])
def test_study_runs_fast(path, tmp_path, capsys):
    spec = importlib.util.spec_from_file_location(path.stem, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    assert module.main(["--fast", "--out", str(tmp_path)]) == 0
    assert any(tmp_path.iterdir()), "a study writes its results"


def test_mpc_tuning_names_a_setting_it_does_not_know(capsys):
    path = next(p for p in STUDIES if p.stem == "mpc_tuning")
    spec = importlib.util.spec_from_file_location(path.stem, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    with pytest.raises(SystemExit) as exc:
        module.main(["--fast", "--variant", "typo:nmpc.w_powr=1"])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert "nmpc.w_powr=1" in err and "w_power" in err
    with pytest.raises(SystemExit):
        module.main(["--fast", "--variant", "x:ekf.wind_std=fast"])
    assert "must be a number" in capsys.readouterr().err
