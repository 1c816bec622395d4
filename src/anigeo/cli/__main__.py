"""``python -m anigeo.cli``: the same as the ``anigeo`` script."""

import sys

from . import main

sys.exit(main())
