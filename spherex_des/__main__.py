"""``python -m spherex_des`` is the ``spherex-des`` command."""

from spherex_des.cli import entry

entry()
