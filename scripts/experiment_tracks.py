"""The object's track in a run's timeseries.csv and what is read from it: the distance from the
lockstep run at the steps both recorded, and the growth of an oscillation (experiment_results.py
reduces each repeat with them).
"""
from collections import namedtuple

try:
    import numpy as np
except ImportError:  # experiment_report.py reports it after argparse, so --help works
    np = None

import run_folder  # beside this file: experiment_report.py put scripts/ on the path

# A second-quarter error below this is numerical noise; flooring it keeps the growth ratio
# finite (and small) for runs that track perfectly.
NOISE_FLOOR_M = 1e-9
# Deviations from the lockstep run below this (1 % of the 10 mm edge) count as no oscillation.
GROWTH_FLOOR_M = 1e-4

Track = namedtuple("Track", "time desired actual")  # object position track, metres


def rms(values):
    return float(np.sqrt(np.mean(np.square(values))))


# time_s, then the object's desired and actual positions (x, y, z each).
OBJECT_COLUMNS = [c for c in run_folder.timeseries_columns(0)
                  if c == "time_s" or c.startswith("object_")]


def read_object_track(path):
    """The object's desired and actual positions from a timeseries.csv; RunFolderError (its text
    names the file) if unusable."""
    cols = run_folder.read_columns(path, OBJECT_COLUMNS)
    data = np.column_stack([cols[c] for c in OBJECT_COLUMNS])
    return Track(time=data[:, 0], desired=data[:, 1:4], actual=data[:, 4:7])


def control_rate_of(track):
    """Rows per second; the median step ignores the gaps a real-time recorder leaves."""
    if track is None or len(track.time) < 2:
        return None
    step = float(np.median(np.diff(track.time)))
    return 1.0 / step if step > 0 else None


def lockstep_gap_m(track, baseline_track, control_rate):
    """(time, |actual - baseline actual|) at the steps both runs recorded, or None if none.

    Rows are matched by step index, not row number, because a real-time recorder can skip
    steps and its time stamps carry rounding noise.
    """
    run_steps = np.rint(track.time * control_rate).astype(np.int64)
    base_steps = np.rint(baseline_track.time * control_rate).astype(np.int64)
    _, run_rows, base_rows = np.intersect1d(run_steps, base_steps, return_indices=True)
    if len(run_rows) == 0:
        return None
    gap = np.linalg.norm(track.actual[run_rows] - baseline_track.actual[base_rows], axis=1)
    return track.time[run_rows], gap


def quarter_rms(time, values):
    """(RMS over the second quarter, RMS over the last quarter) of the time span, or None."""
    span = time[-1] - time[0]
    if span <= 0:
        return None
    phase = (time - time[0]) / span
    second, last = values[(phase >= 0.25) & (phase < 0.5)], values[phase >= 0.75]
    if len(second) == 0 or len(last) == 0:
        return None
    return rms(second), rms(last)


def oscillation_growth(track):
    """RMS |actual - desired| of the object over the last quarter over the second quarter."""
    quarters = quarter_rms(track.time, np.linalg.norm(track.actual - track.desired, axis=1))
    return None if quarters is None else quarters[1] / max(quarters[0], NOISE_FLOOR_M)


def lockstep_growth(time, gap):
    """The same ratio for the deviation from the lockstep run.

    The trajectory's moves and the force pulses make |actual - desired| change a lot in a
    healthy run (the lockstep baseline of centralized.yaml alone scores 2.2 over 3 s and 10
    over 12 s), so the raw ratio cannot tell an oscillation from the script. The deviation from
    the lockstep run shares none of that; below GROWTH_FLOOR_M it is noise, hence the floor.
    """
    quarters = quarter_rms(time, gap)
    if quarters is None:
        return None
    return max(quarters[1], GROWTH_FLOOR_M) / max(quarters[0], GROWTH_FLOOR_M)
