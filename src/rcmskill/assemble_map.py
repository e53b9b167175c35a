"""``python -m rcmskill.assemble_map``: see :mod:`rcmskill.reporting.assemble_map`."""

import sys

from .reporting.assemble_map import main

if __name__ == "__main__":
    sys.exit(main())
