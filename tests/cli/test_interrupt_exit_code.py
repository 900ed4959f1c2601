"""``python -m wecs_ocp.cli`` exits with 130 after a Ctrl-C, whatever Python was running when it came.

A KeyboardInterrupt that ends a string ``exec`` (what the dataclasses run while a subcommand's
modules are imported) marks the interpreter as interrupted; under ``python -m`` CPython then ends
the process by SIGINT (return code -2) although ``main`` caught the interrupt and returned 130.
"""
from __future__ import annotations

import subprocess
import sys
import textwrap

DRIVER = textwrap.dedent("""
    import runpy
    import wecs_ocp.cli as cli

    def interrupted_import():
        exec("raise KeyboardInterrupt")   # as a Ctrl-C inside a dataclass's generated method

    cli.build_parser = interrupted_import
    runpy.run_module("wecs_ocp.cli", run_name="__main__", alter_sys=True)
""")


def test_a_ctrl_c_inside_a_string_exec_still_exits_130(tmp_path):
    (tmp_path / "driver.py").write_text(DRIVER)
    done = subprocess.run([sys.executable, "-m", "driver", "info"], cwd=tmp_path, capture_output=True, text=True,
                          timeout=120)
    assert done.returncode == 130, done.stderr
    assert done.stderr.strip() == "wecs-ocp info: interrupted; nothing was saved"
