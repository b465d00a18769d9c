"""The rig firmware: CircuitPython files copied to the Trinket M0's CIRCUITPY drive.

Only :mod:`station.firmware.protocol` is meant to be imported on the host (it is the one
definition of the frame format). ``boot.py`` and ``code.py`` run on the board, and on the
host only inside the virtual rig (:mod:`station.sim.rig`), never by import. ``install.py``
is host-only and is never copied to the board.
"""
