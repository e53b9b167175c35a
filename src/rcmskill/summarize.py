"""``python -m rcmskill.summarize``: see :mod:`rcmskill.reporting.summarize`."""

import sys

from .reporting.summarize import main

if __name__ == "__main__":
    sys.exit(main())
