"""The ``samplekit`` command installed with the package: the same program as the Rust binary
(``samplekit --help``)."""

import os
import sys

from . import _samplekit


def main() -> None:
    # `samplekit study --scheduler` runs the Python side of a study in an interpreter that can
    # import samplekit: this one, unless SAMPLEKIT_PYTHON names another
    os.environ.setdefault("SAMPLEKIT_PYTHON", sys.executable)
    sys.stdout.flush()
    sys.exit(_samplekit.cli_main(["samplekit", *sys.argv[1:]]))


if __name__ == "__main__":
    main()
