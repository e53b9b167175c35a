"""``python -m rcmskill.bench``: see :mod:`rcmskill.reporting.bench`."""

import sys

from .reporting.bench import main

if __name__ == "__main__":
    sys.exit(main())
