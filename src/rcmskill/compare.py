"""``python -m rcmskill.compare A B``: see :mod:`rcmskill.reporting.compare`."""

import sys

from .reporting.compare import main

if __name__ == "__main__":
    sys.exit(main())
