"""Cells grouped for the experiment report: which conditions vary, a legend for each group, and
the delay margin of each group (the largest delay that still carries the object well).
"""
import json


# ----------------------------------------------------------------------------- grouping

def group_key(cell, excluded):
    """What a cell shares with the others of its line in a plot: everything but `excluded`."""
    others = tuple(sorted((k, json.dumps(v)) for k, v in cell.conditions.items() if k != excluded))
    return (cell.scenario_name, cell.profile, others)


# How a condition's value reads in a legend: words stand alone ("chain", "udp_loopback"),
# numbers with their unit.
CONDITION_LEGENDS = {
    "history_depth": lambda v: f"depth {v}",
    "deadline_ms": lambda v: f"deadline {v:g} ms",
    "sensor_rate_hz": lambda v: f"sensor {v:g} Hz",
    "loss_percent": lambda v: f"{v} % loss",
    "delay_mean_s": lambda v: f"delay {1e3 * v:g} ms",
    "delay_amplitude_s": lambda v: f"delay +/- {1e3 * v:g} ms",
    "control_rate_hz": lambda v: f"{v:g} Hz control",
}


def condition_legend(key, value):
    if key in CONDITION_LEGENDS and isinstance(value, (int, float)):
        return CONDITION_LEGENDS[key](value)
    if isinstance(value, str):
        return value
    return f"{key.replace('_', ' ')} {value}"


def group_label(cell, excluded):
    pairs = [condition_legend(k, v) for k, v in cell.varied if k != excluded]
    return ", ".join(pairs) or "all cells"


def groups_of(cells, excluded):
    """{key: (label, [cells])}, in the order the cells come."""
    groups = {}
    for cell in cells:
        key = group_key(cell, excluded)
        groups.setdefault(key, (group_label(cell, excluded), []))[1].append(cell)
    labels = [label for label, _ in groups.values()]
    # Cells can differ in what `varied` does not name (e.g. one profile per sub-matrix); then
    # the label alone would show two lines under one name.
    return {key: (label + f" ({key[0]}, {key[1]})" if labels.count(label) > 1 else label, members)
            for key, (label, members) in groups.items()}


def condition_varies(cells, condition, x_of=None):
    x_of = x_of or (lambda c: c.condition(condition))
    return len({x_of(c) for c in cells}) > 1


# ----------------------------------------------------------------------------- delay margin

def delay_margins(cells):
    """Per group of cells that differ only in delay_mean_s: where carrying well stops."""
    margins = []
    for label, members in groups_of(cells, "delay_mean_s").values():
        if len({c.condition("delay_mean_s") for c in members}) < 2:
            continue  # one delay tried: no edge to look for
        points = sorted((c.condition("delay_mean_s"), c.carries_well) for c in members
                        if c.carries_well is not None)
        margin = describe_margin(points)
        margin.update(group=label, scenario_name=members[0].scenario_name,
                      profile=members[0].profile, delays_s=[d for d, _ in points],
                      carries_well=[w for _, w in points])
        margins.append(margin)
    return margins


def describe_margin(points):
    """points: sorted [(delay_s, carries_well)]. The edge is the first delay that fails."""
    failing = [d for d, well in points if not well]
    if not points:
        return {"last_good_s": None, "first_bad_s": None, "text": "no finished runs yet"}
    if not failing:
        return {"last_good_s": points[-1][0], "first_bad_s": None,
                "text": f"carries well up to the largest delay tried ({points[-1][0]:g} s)"}
    first_bad = failing[0]
    good_below = [d for d, well in points if well and d < first_bad]
    if good_below:
        text = f"the edge lies between {good_below[-1]:g} s and {first_bad:g} s"
    else:
        text = f"does not carry well even at the smallest delay tried ({first_bad:g} s)"
    recovered = [f"{d:g}" for d, well in points if well and d > first_bad]
    if recovered:  # not monotonic: say so rather than hide it behind one edge
        text += f" (but carries well again at {', '.join(recovered)} s)"
    return {"last_good_s": good_below[-1] if good_below else None, "first_bad_s": first_bad,
            "text": text}
