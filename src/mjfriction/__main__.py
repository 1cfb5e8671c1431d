"""``python -m mjfriction`` is the ``mjfriction`` command."""

import signal
import sys


def _term(signum, frame):
    raise KeyboardInterrupt("SIGTERM")


if __name__ == "__main__":
    signal.signal(signal.SIGTERM, _term)  # main() installs its own at once; this covers importing the CLI
    try:
        from .cli import main
    except KeyboardInterrupt as e:  # a signal while the interpreter imports the CLI: one line, no traceback
        print(f"mjfriction: error: interrupted by {e.args[0] if e.args else 'SIGINT'}", file=sys.stderr)
        sys.exit(1)
    sys.exit(main())
