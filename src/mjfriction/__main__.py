"""``python -m mjfriction`` is the ``mjfriction`` command."""

import sys

if __name__ == "__main__":
    try:
        from .cli import main
    except KeyboardInterrupt:  # Ctrl-C while the interpreter imports the CLI: one line, no traceback
        print("mjfriction: error: interrupted", file=sys.stderr)
        sys.exit(1)
    sys.exit(main())
