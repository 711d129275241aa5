"""`python -m mm_drake.cli`: the `mm-drake` command."""

import sys

from . import main

sys.exit(main())
