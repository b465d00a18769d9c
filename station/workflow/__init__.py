"""The UI-free bench workflow: batch plans, the batch state machine, the demo batch.

The Textual app and the headless demo are both thin layers over this package; it never
imports Textual.
"""
