"""``python -m attsync_verify.cli``: the same as the ``attsync-verify`` command."""

import sys

from . import main

sys.exit(main())
