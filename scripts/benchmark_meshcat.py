"""What the Meshcat recordings and the live view cost: the size of one recording, the time to make
one from a trial's log, to replay a trial in the live view, a headless browser's screenshot, and
(with --trials N) N trials run with and without the live view.

    .venv/bin/python scripts/benchmark_meshcat.py              # one `working` trial of 2 s
    .venv/bin/python scripts/benchmark_meshcat.py --trials 20  # + the run with --meshcat's view

It prints figures and asserts nothing.
"""

from __future__ import annotations

import argparse
import pathlib
import statistics
import tempfile
import time

from mm_drake.config import load_config
from mm_drake.experiment.results import read_log
from mm_drake.studies.run import run_experiment
from mm_drake.teams.planar import PAPER_TEAM
from mm_drake.testing import browser
from mm_drake.viewer import meshcat_scene as ms


def _median_time(work, repetitions: int) -> float:
    times = []
    for _ in range(repetitions):
        start = time.perf_counter()
        work()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def run_wall(config, out, live=None) -> float:
    """Wall time of the whole run (trials, writing them, the live view's replays), s."""
    start = time.perf_counter()
    run_experiment(config, out, on_log=live.offer if live else None)
    if live:
        live.finish()
    return time.perf_counter() - start


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--trials", type=int, default=0, help="also time N trials with and without the live view"
    )
    parser.add_argument("--repetitions", type=int, default=5)
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        out = pathlib.Path(tmp) / "one"
        run_experiment(load_config("working", ["trials=1"]), out)
        seconds = _median_time(lambda: ms.write_recording(out, 1), args.repetitions)
        page = ms.recording_path(out, 1)
        log = read_log(out / "logs" / "trial_0001.npz")
        replay = ms.Replay.from_log(log, PAPER_TEAM)
        print(
            f"one recording (trial of {log['times'][-1]:.2f} s, {len(log['times'])} samples, "
            f"{len(replay.frames())} frames): {page.stat().st_size / 1e6:.2f} MB, "
            f"{1e3 * seconds:.0f} ms to make (median of {args.repetitions})"
        )
        live = ms.LiveView()
        seconds = _median_time(lambda: live.show(1, log), args.repetitions)
        print(f"live view: {1e3 * seconds:.1f} ms to replay one trial there")
        if browser.find_browser():
            seconds = _median_time(
                lambda: browser.screenshot(page, pathlib.Path(tmp) / "shot.png"),
                max(1, args.repetitions // 2),
            )
            print(f"headless Chromium screenshot of the recording: {seconds:.2f} s")
        else:
            print("no headless Chromium: no screenshot timed")
        if args.trials:
            config = load_config("working", [f"trials={args.trials}"])
            plain = run_wall(config, pathlib.Path(tmp) / "plain")
            live = ms.LiveView()
            with_view = run_wall(config, pathlib.Path(tmp) / "live", live)
            print(
                f"{args.trials} trials: {plain:.2f} s without the live view, {with_view:.2f} s "
                f"with it ({len(live.shown)} trials replayed there: {live.shown})"
            )


if __name__ == "__main__":
    main()
