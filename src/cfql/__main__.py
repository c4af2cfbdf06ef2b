"""``python -m cfql`` is the ``cfql`` command."""

import sys

from cfql.cli import main

sys.exit(main())
