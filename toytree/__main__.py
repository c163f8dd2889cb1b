"""``python -m toytree``: see ``toytree.cli``."""

import sys

from toytree.cli import main

sys.exit(main())
