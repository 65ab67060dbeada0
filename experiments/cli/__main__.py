"""``python -m experiments.cli``: the ``pursuit-bn`` command."""

import sys

from experiments.cli.parser import main

sys.exit(main())
