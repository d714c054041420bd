"""Subcommands of the ``redarm`` CLI, one module each (see ``planners.cli``)."""
