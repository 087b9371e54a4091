"""``python -m pyperlin_cl`` runs the ``pyperlin-cl`` command."""

import sys

from .cli import main

sys.exit(main())
