"""Readers and writers of the map formats usvplan understands.

One module per format; :mod:`usvplan.maps.io` dispatches to them by file extension
through its format table. See ``docs/formats.md`` for every convention.
"""
