"""Reading a run folder (`ramppi run --out`, or a study's points/<id>/): shared by the tools."""
import collections
import csv
import os


def warmup_laps(run_dir):
    """run.warmup_laps of the run's config.toml (default 1): laps below it are not scored."""
    try:
        import tomllib
        with open(os.path.join(run_dir, "config.toml"), "rb") as f:
            return int(tomllib.load(f).get("run", {}).get("warmup_laps", 1))
    except Exception:  # no tomllib (python < 3.11) or no config.toml
        return 1


Step = collections.namedtuple("Step", "t x y lap scored entered exited")


def log_file(run_dir):
    """A run folder's log: log.csv, or log.csv.tmp for a run cut short (killed, or a failed write:
    ramppi writes log.csv.tmp and renames it to log.csv when the run is over); None when neither."""
    for name in ("log.csv", "log.csv.tmp"):
        f = os.path.join(run_dir, name)
        if os.path.isfile(f):
            return f
    return None


def log_steps(run_dir):
    """The logged plant steps of a run folder's log.csv, in order, as Steps: the time t, the
    position (the log's 2nd and 3rd columns, the plant's x and y for every dynamics plugin), the
    lap, whether the lap is scored (lap >= run.warmup_laps), whether this step entered an
    obstacle (in_obstacle = 1 after a logged step with 0) and whether it left the track
    (off_track = 1 after a logged step with 0)."""
    warm = warmup_laps(run_dir)
    inside = off = False
    with open(log_file(run_dir), newline="") as f:
        for row in csv.DictReader(f):
            values = list(row.values())
            if None in values or None in row:  # a last line cut short (a run killed mid-write)
                break
            lap = int(float(row["lap"]))
            now_in, now_off = float(row["in_obstacle"]) != 0, float(row["off_track"]) != 0
            yield Step(float(row["t"]), float(values[1]), float(values[2]), lap, lap >= warm,
                       now_in and not inside, now_off and not off)
            inside, off = now_in, now_off

