"""One worker process of a pipeline, as ``soda worker ROLE --spec FILE --pipeline P``:
``soda_rs.experiment`` starts three per pipeline as ``python -m soda_rs._worker``."""

import sys

from . import _native

if __name__ == "__main__":
    sys.exit(_native.worker_main(sys.argv[1:]))
