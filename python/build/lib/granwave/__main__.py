"""``python -m granwave``: same as the ``granwave`` console script."""

import sys

from .cli import main

sys.exit(main())
