"""``python -m exactquads`` runs the command-line interface."""

import sys

from exactquads.cli import main

sys.exit(main())
