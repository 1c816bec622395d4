"""``python -m anigeo.cli``: the same as the ``anigeo`` script."""

import sys

from . import main

# Guarded so that importing the module (pytest's doctest collection does) has
# no side effect; ``python -m`` runs it as ``__main__``.
if __name__ == "__main__":
    sys.exit(main())
