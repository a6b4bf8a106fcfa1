"""Progress without a terminal: whole lines every few seconds, not carriage-return redraws."""

import io
import os
import subprocess
import sys

from baxter2048 import progress


def test_tqdm_bars_write_a_line_every_interval_without_a_terminal():
    code = ("from baxter2048 import progress; progress.configure(interval_s=0.2)\n"
            "import time; from tqdm import tqdm\n"
            "for _ in tqdm(range(40), desc='work'): time.sleep(0.025)\n")
    # Without TQDM_* variables: a CLI run earlier in this process (cli.main) has set them for its children.
    env = {k: v for k, v in os.environ.items() if not k.startswith("TQDM_")}
    err = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, env=env).stderr
    lines = [line for line in err.split("\n") if line.strip()]
    assert 3 <= len(lines) <= 12, err  # about one every 0.2 s over 1 s, plus the first and the last
    assert all(line.count("work:") == 1 for line in lines), err  # one bar a line, never redrawn in place
    assert "40/40" in lines[-1]


def test_status_line_prints_at_most_every_interval_and_the_last_at_close():
    out = io.StringIO()
    status = progress.StatusLine(out, interval_s=3600)
    for i in range(100):
        status.update(f"move {i}")
    status.close()
    assert out.getvalue() == "move 0\nmove 99\n"


def test_status_line_redraws_in_place_on_a_terminal():
    class Terminal(io.StringIO):
        def isatty(self):
            return True

    out = Terminal()
    status = progress.StatusLine(out)
    status.update("move 1")
    status.update("move 2")
    status.close()
    assert out.getvalue() == "\rmove 1\rmove 2\n"
