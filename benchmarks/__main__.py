"""``python -m benchmarks``: every bench module into one JSON and one Markdown table."""
import sys

from .report import main

sys.exit(main())
