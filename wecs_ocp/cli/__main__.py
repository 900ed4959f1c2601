"""``python -m wecs_ocp.cli``: the same command line as the ``wecs-ocp`` script."""
import sys

from . import main

code = main()
# A KeyboardInterrupt that ends a string exec() (the dataclasses build their methods so, at import
# time) leaves CPython's "unhandled keyboard interrupt" mark set even when main() caught it; under
# ``python -m`` the interpreter then kills itself with SIGINT instead of exiting with main's code
# (CPython's run_eval_code_obj and Py_RunMain). Each string exec clears the mark when it starts.
exec("")
sys.exit(code)
