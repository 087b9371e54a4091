"""``python -m pyperlin_cl.cli`` runs the ``pyperlin-cl`` command."""

import sys

from . import main

sys.exit(main())
