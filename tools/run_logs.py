"""Reading a run folder (`ramppi run --out`, or a study's points/<id>/): shared by the tools."""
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


def steps(run_dir):
    """The logged plant steps of a run folder's log.csv, in order, as (x, y, lap, scored,
    entered): the position (the log's 2nd and 3rd columns, the plant's x and y for every
    dynamics plugin), the lap, whether the lap is scored (lap >= run.warmup_laps), and whether
    this step entered an obstacle (in_obstacle = 1 after a logged step with 0)."""
    warm = warmup_laps(run_dir)
    inside = False
    with open(os.path.join(run_dir, "log.csv"), newline="") as f:
        for row in csv.DictReader(f):
            values = list(row.values())
            lap = int(float(row["lap"]))
            now = float(row["in_obstacle"]) != 0
            yield float(values[1]), float(values[2]), lap, lap >= warm, now and not inside
            inside = now
