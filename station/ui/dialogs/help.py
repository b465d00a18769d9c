"""The help screen: the keys and the bench workflow on one page."""

from __future__ import annotations

from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import VerticalScroll
from textual.screen import ModalScreen
from textual.widgets import Markdown

HELP = """\
# Shape-Haptics Station — keys

**Esc**, `q` or `?` closes this help.

**Screens**: `1` Rig · `2` Batch · `3` Live · `4` Runs · `5` Springs · `6` Compare · `7` Report.
`Ctrl+P` opens the command palette, `?` this help, `q` quits (the rig is closed cleanly).

## A batch, cut by cut (screen 2)
1. **Enter** when the prompt says *Mount profile C, cut 2 of 3*: the station tares
   (leave the slider at rest) and starts recording.
2. Press and release the slider the number of cycles shown; recording stops by itself
   (`x` stops it early).
3. Review the curve: **Enter** accepts, `r` retakes (the first file is kept), `f` flags
   the cut with a note.
4. When every cut is done, **Enter** writes the report (screen 7 shows where).

Before starting: `e` sets cuts × cycles, `a` adds a profile (a file or a generator),
`d` drops the last one, `o` keeps only the first, `s` saves the plan (TOML), `l` loads one.

Only good cuts count: a recording that did not end *ok* (stopped, aborted, failed) is not
accepted by Enter — Enter retakes it; `a` accepts it anyway with a reason, recorded in the
batch as an override. Quitting during a recording asks first.

A batch interrupted by a crash or a pulled cable resumes where it stopped: open the
station again and press `u` on the Batch screen, then choose the batch.

## Rig (screen 1)
`Enter` connects to the selected port · `t` tare · `c` calibrate force with a known mass ·
`d` calibrate displacement with two stops · `p` rescan ports.

## Runs, Compare, Springs, Report
Runs: type to filter, `Enter` opens a run, `n` adds a note.
Compare (any batch, finished or not): `[` / `]` choose the profile, `b` the batch. Springs: `r` records the next sample, `f` fits.
Report: `g` generates the batch report.
"""


class HelpScreen(ModalScreen[None]):
    DEFAULT_CSS = """
    HelpScreen { align: center middle; }
    HelpScreen > VerticalScroll {
        width: 90%; max-width: 100; height: 90%; border: thick $accent; background: $surface;
    }
    """
    BINDINGS = [Binding("escape,q,question_mark", "dismiss", "Close")]

    def compose(self) -> ComposeResult:
        with VerticalScroll():
            yield Markdown(HELP)
