"""The ``fiberpencil`` command that installing the package puts on PATH:
the command line itself, run in this process."""

import sys

from . import _fiberpencil


def main() -> None:
    sys.exit(_fiberpencil.main(["fiberpencil", *sys.argv[1:]]))
