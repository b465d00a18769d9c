"""Benchmarks: ``python -m station.bench NAME`` prints its figures.

Each benchmark is a module ``station.bench.<name>`` with a ``main(argv) -> int``.
Speed is measured here, never in timed tests.
"""
