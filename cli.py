"""Thin shim: ``python cli.py ...`` behaves like ``legforce ...``."""

import sys

from legforce.cli import main

if __name__ == "__main__":
    sys.exit(main())
