"""Pictures and the HTML report, built only from the files of a run directory.

This package is the only place matplotlib is imported, and nothing in the simulation imports it:
the CLI (``report``, ``compare``, ``run --plots``) is its only caller.  The pure parts (reading a
run directory, replaying robot states, the explored map and link statistics from the event log)
live in :mod:`rundata`, :mod:`replay` and :mod:`explored`; the figures in :mod:`figures` and
:mod:`maps`; the assembled outputs in :mod:`build`, :mod:`html` and :mod:`compare`.
"""
