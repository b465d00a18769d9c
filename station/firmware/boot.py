# Shape-Haptics Station rig: runs once at power-on, before code.py.
# Enables the second USB serial channel (usb_cdc.data) for the station wire protocol,
# keeping the console channel for the REPL and error messages. Changes here take effect
# only after a hard reset (press the reset button or unplug the board).
import usb_cdc

usb_cdc.enable(console=True, data=True)
