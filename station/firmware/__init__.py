"""The rig firmware: the CircuitPython files copied to the Trinket M0's CIRCUITPY drive.

Everything in this folder but this file goes on the board. :mod:`station.firmware.protocol`
is also imported by the host (it is the one definition of the frame format); ``boot.py``,
``code.py`` and the modules they import run on the board, and on the host only inside the
virtual rig (:mod:`station.sim.rig`), never by import. The installer is host code:
:mod:`station.firmware_install`.
"""
