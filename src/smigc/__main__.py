"""``python -m smigc``: the command-line interface."""

from smigc.cli import main

raise SystemExit(main())
