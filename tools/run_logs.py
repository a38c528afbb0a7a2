"""Reading a run folder (`ramppi run --out`, or a study's points/<id>/): shared by the tools."""
import os


def warmup_laps(run_dir):
    """run.warmup_laps of the run's config.toml (default 1): laps below it are not scored."""
    try:
        import tomllib
        with open(os.path.join(run_dir, "config.toml"), "rb") as f:
            return int(tomllib.load(f).get("run", {}).get("warmup_laps", 1))
    except Exception:  # no tomllib (python < 3.11) or no config.toml
        return 1
