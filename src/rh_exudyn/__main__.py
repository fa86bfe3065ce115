"""``python -m rh_exudyn`` runs the command-line interface."""

import sys

from rh_exudyn.cli import main

sys.exit(main())
