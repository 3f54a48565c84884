"""``python -m legforce`` runs the CLI."""

import sys

from legforce.cli import main

sys.exit(main())
