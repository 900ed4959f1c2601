"""Shared fixtures of the CLI tests."""
import pytest

from wecs_ocp.cli import main


@pytest.fixture
def run(capsys, monkeypatch, shared_model):
    """Run ``wecs-ocp ARGV...`` in-process: returns (exit code, stdout, stderr). The commands of
    wecs_ocp.cli.linear (trim, linearize, campbell, power-curve) get their model from
    tests/conftest.py's shared_model: the same model for the same turbine and options."""
    import wecs_ocp.cli.linear
    monkeypatch.setattr(wecs_ocp.cli.linear, "preset_model", shared_model)

    def _run(*argv):
        code = main(list(argv))
        out = capsys.readouterr()
        return code, out.out, out.err
    return _run
