"""``python -m heteroagg.bench <subcommand>``."""

import sys

from heteroagg.bench import main

sys.exit(main())
