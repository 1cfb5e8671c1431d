"""The built-in subcommands (``run``, ``sweep``, ``list``, ``init``, ``replay``, ``report``, ``schema``,
``export``, ``identify``): a plugin package like the papers' (entry point ``core`` in ``mjfriction.plugins``),
one module per command, each registering itself with :func:`mjfriction.registry.command`. The CLI
(:mod:`mjfriction.cli`) lists them from this package's ``index.toml`` and imports this package only to run one.
"""

from ..registry import import_package_modules

import_package_modules(__name__, __path__)
