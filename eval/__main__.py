"""`python3 -m eval ...` (from the repository root): the evaluation's command line."""
import sys

from .cli import main

sys.exit(main())
