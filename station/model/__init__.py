"""The station's model: profiles, mechanisms, springs, the FD estimator and the analyses.

Pure functions and frozen dataclasses; no UI, no serial I/O.
"""
