"""``python -m truck_env.bench [--quick]``: the same run as ``truck-env bench [--quick]``."""

import sys

from truck_env.bench import main_cli

sys.exit(main_cli("--quick" in sys.argv, None, None, None))
