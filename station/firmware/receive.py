# Bytes in from the data port, frames out of them (protocol.scan), each to commands.handle.
# (One function: every distinct name stays in the board's heap as a qstr.)

import commands
import protocol


def poll(rig, timeout):
    port = rig.port
    data = None
    if timeout > 0:
        port.timeout = timeout
        data = port.read(1)
        if data:
            rig.rx.extend(data)
    n = port.in_waiting
    if n:
        rig.rx.extend(port.read(n))
    if not data and not n:
        return
    rx = rig.rx
    start = 0
    end = len(rx)
    while start < end:
        status, i, n = protocol.scan(rx, start, end)
        if status == 1:
            try:
                text = str(rx[i + 4:i + n - 2], "ascii")
            except ValueError:  # UnicodeError: a host bug, not a reason to stop
                rig.error("bad_frame", "command payload is not ASCII", rx[i + 2])
            else:
                commands.handle(rig, rx[i + 2], text)
            start = i + n
        elif status == -1:
            rig.bad_frames += 1
            start = i + 1
        else:  # 0: a frame still arriving at i; 2: no sync before i
            start = i
            break
    rx = rx[start:]
    # what is kept while the rest of a frame arrives (a command frame is < 100 bytes)
    rig.rx = rx[len(rx) - 128:] if len(rx) > 128 else rx
