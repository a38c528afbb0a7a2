#!/usr/bin/env python3
"""`ramppi study --executor slurm` on a real single-node Slurm (tools/start_local_slurm.sh).

  slurm_study.py RAMPPI SOURCE_DIR WORK_DIR

1. A tiny study (2 controllers x 2 seeds, a few seconds of simulation each) submitted with
   --executor slurm (2 points per array task, at most 2 tasks at once), waited for (the collect
   job included), its results.csv compared with the same study run by the local executor: the
   same rows, bit for bit, but for the wall-clock columns (wall_s, iteration_ms_*).
2. Faults: a study with a point that cannot run (alpha = 1.5) and two longer points, one task
   per point; one task is cancelled with scancel while its point runs. --status then lists the
   cancelled point and the bad one as failed (with the error), the other done; submitted again,
   only those two run; the final results.csv has one row per point (none lost or doubled), the
   good points' rows equal to the local executor's.
3. Issue 26: a study into a folder with a '%' in its name runs (Slurm would expand it in
   --output); a local study into a folder whose array is queued is refused; --status with a
   broken SLURM_CONF names squeue's failure, within its time limit.

It uses the local Slurm of tools/start_local_slurm.sh (SLURM_CONF=/var/tmp/ramppi-slurm/slurm.conf,
its own ports), never a cluster the machine may belong to; it starts it where it is not up and
this runs as root. Exit 77 (ctest: skipped) with the reason where Slurm cannot start here.
"""
import csv
import io
import os
import shutil
import subprocess
import sys
import time

SKIP = 77
STATE = "/var/tmp/ramppi-slurm"
WAIT_S = 240

ramppi, source, work = sys.argv[1], sys.argv[2], sys.argv[3]
env = dict(os.environ, SLURM_CONF=os.path.join(STATE, "slurm.conf"))
t_start = time.monotonic()


def read(path):
    with open(path) as f:
        return f.read()


def skip(why):
    print(f"SKIPPED: no Slurm test: {why}")
    sys.exit(SKIP)


def run(cmd, check=True, **kw):
    r = subprocess.run(cmd, env=env, capture_output=True, text=True, **kw)
    if check and r.returncode != 0:
        print(f"FAILED: {' '.join(cmd)} exited {r.returncode}\n{r.stdout}\n{r.stderr}")
        sys.exit(1)
    return r


failures = []


def check(cond, what):
    print(("ok   " if cond else "FAIL ") + what)
    if not cond:
        failures.append(what)


def slurm_up():
    if not shutil.which("sinfo") or not os.path.exists(env["SLURM_CONF"]):
        return False
    try:  # (sinfo waits for a controller that is not there: ask the pid file first)
        os.kill(int(read(os.path.join(STATE, "slurmctld.pid"))), 0)
    except (OSError, ValueError):
        return False
    r = subprocess.run(["sinfo", "-h", "-o", "%T"], env=env, capture_output=True, text=True, timeout=15)
    return r.returncode == 0 and any(s in r.stdout for s in ("idle", "mixed", "allocated"))


# ---- a Slurm to submit to
if not slurm_up():
    if not shutil.which("slurmctld") or not shutil.which("munged"):
        skip("Slurm is not installed (Debian: apt-get install slurm-wlm munge, or "
             "tools/install_deps.sh --slurm)")
    if os.geteuid() != 0:
        skip("the local Slurm is not up and starting it needs root (sudo tools/start_local_slurm.sh)")
    t0 = time.monotonic()
    r = subprocess.run([os.path.join(source, "tools", "start_local_slurm.sh"), STATE], env=env,
                       capture_output=True, text=True, timeout=120)
    if r.returncode != 0:
        skip(f"tools/start_local_slurm.sh could not start Slurm here (exit {r.returncode}):\n"
             f"{r.stdout}{r.stderr}")
    print(f"started the local Slurm in {time.monotonic() - t0:.1f} s: {r.stdout.strip()}")
t_slurm = time.monotonic()

shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)


def base(duration_s):
    return f"""
[controller]
samples = 48
rollouts = 4
horizon = 15
dt_s = 0.05
lambda = 0.5
eta = 0.1
seed = 1
threads = 1
control_std = [0.5, 1.5]
u_min = [0.0, -3.0]
u_max = [2.0, 3.0]
u_init = [1.0, 0.0]
[controller.risk]
plugin = "cvar"
alpha = 0.5
bound = 0.5
penalty = 10.0
[dynamics]
plugin = "unicycle"
[[cost]]
plugin = "track_boundary"
weight = 2.0
[[terminal_cost]]
plugin = "progress"
c4 = 0.0
c5 = 2.0
max_speed_mps = 3.0
[disturbance]
plugin = "gaussian"
std = [0.5]
scale = [0.05]
[world]
track = "{source}/configs/tracks/oval.toml"
[plant]
dt_s = 0.025
seed = 3
initial_state = [1.5, 0.0, 1.5708]
[plant.disturbance]
plugin = "gaussian"
std = [0.5]
scale = [0.025]
[run]
duration_s = {duration_s}
log_every = 2
"""


def write(name, text):
    with open(os.path.join(work, name), "w") as f:
        f.write(text)
    return os.path.join(work, name)


def masked(text):
    """results.csv rows with the wall-clock columns blanked, by id."""
    rows = list(csv.reader(io.StringIO(text)))
    head = rows[0]
    wall = [i for i, h in enumerate(head) if h == "wall_s" or h.startswith("iteration_ms")]
    out = {}
    for r in rows[1:]:
        for i in wall:
            r[i] = "*"
        out.setdefault(r[0], []).append(r)
    return head, out


def jobs_of(out_dir, submission):
    jobs = {}
    for line in read(os.path.join(out_dir, "slurm", f"submit-{submission}", "jobs.txt")).split("\n"):
        if line:
            k, v = line.split()
            jobs[k] = v
    return jobs


def wait_for(job_ids, what):
    """Until none of the jobs is in the queue (bounded)."""
    t0 = time.monotonic()
    while time.monotonic() - t0 < WAIT_S:
        r = run(["squeue", "-h", "-r", "-j", ",".join(job_ids), "-o", "%i %T"], check=False)
        if r.returncode == 0 and not r.stdout.strip():
            return time.monotonic() - t0
        if r.returncode != 0 and "Invalid job id" in r.stderr:
            return time.monotonic() - t0
        time.sleep(0.5)
    print(run(["squeue", "-a"], check=False).stdout)
    print(f"FAILED: {what}: jobs {job_ids} still queued after {WAIT_S} s")
    sys.exit(1)


def task_lines(out_dir, submission):
    return [l.split() for l in read(os.path.join(out_dir, "slurm", f"submit-{submission}", "tasks.txt")).splitlines()]


# ---- 1. a tiny study: Slurm against the local executor
write("base.toml", base(3.0))
tiny = write("tiny.toml", """
[study]
base = "base.toml"
seeds = [1, 2]
[variants.controller]
ra_mppi = { }
mppi = { risk = false }
""")
L, S = os.path.join(work, "local"), os.path.join(work, "slurm")
t0 = time.monotonic()
run([ramppi, "study", tiny, "--out", L, "--quiet", "--no-plot", "--workers", "2"])
t_local = time.monotonic() - t0
t0 = time.monotonic()
sub = run([ramppi, "study", tiny, "--out", S, "--executor", "slurm", "--points-per-task", "2",
           "--max-parallel", "2", "--time", "00:05:00"])
print(sub.stdout.strip())
jobs = jobs_of(S, 1)
t_wait = wait_for([jobs["array"], jobs["collect"]], "the tiny study")
t_slurm_study = time.monotonic() - t0
check(len(task_lines(S, 1)) == 2, "4 points in 2 array tasks")
check(os.path.exists(os.path.join(S, "slurm", "submit-1", "collect.out")), "the collect job ran")
lh, lrows = masked(read(os.path.join(L, "results.csv")))
sh, srows = masked(read(os.path.join(S, "results.csv")))
check(lh == sh, "results.csv: the same columns")
check(len(srows) == 4 and all(len(v) == 1 for v in srows.values()), "results.csv: 4 rows, one per point")
check(lrows == srows, "results.csv: the same rows as the local executor (wall-clock columns aside)")
check([r[0] for r in csv.reader(io.StringIO(read(os.path.join(S, "results.csv"))))] ==
      [r[0] for r in csv.reader(io.StringIO(read(os.path.join(L, "results.csv"))))],
      "results.csv: the rows in the same order")
check(os.path.exists(os.path.join(S, "aggregate.csv")), "aggregate.csv written by the collect job")
st = run([ramppi, "study", "--status", S]).stdout
check("4 points: 4 done, 0 running, 0 failed, 0 pending" in st, "--status: 4 done")
again = run([ramppi, "study", tiny, "--out", S, "--executor", "slurm"]).stdout
check("nothing to submit" in again, "submitted again when finished: nothing to submit")

# ---- 2. faults: a point that cannot run, a task cancelled mid-point, resubmission
# Long enough that the cancel below lands mid-run (a 60 s run took 0.26 s once the fused risk
# kernel packed rollouts of several samples per call, and the cancelled point finished first).
write("long.toml", base(600.0))
faults = write("faults.toml", """
[study]
base = "long.toml"
seeds = [1, 2]
[variants.setting]
good = { }
bad = { "controller.risk.alpha" = 1.5 }
""")
LF, SF = os.path.join(work, "faults-local"), os.path.join(work, "faults-slurm")
run([ramppi, "study", faults, "--out", LF, "--quiet", "--no-plot", "--workers", "2"], check=False)
run([ramppi, "study", faults, "--out", SF, "--executor", "slurm", "--time", "00:05:00"])
jobs = jobs_of(SF, 1)
tasks = task_lines(SF, 1)
victim = "setting-good_seed-2"
victim_task = next(i for i, t in enumerate(tasks) if victim in t)
pdir = os.path.join(SF, "points", victim)
t0 = time.monotonic()
started = False
while time.monotonic() - t0 < WAIT_S:
    parts = [p for p in os.listdir(pdir) if p.startswith(".partial-")] if os.path.isdir(pdir) else []
    # log.csv is written as log.csv.tmp and renamed when whole (the checked writes).
    if any(os.path.exists(os.path.join(pdir, p, f)) for p in parts for f in ("log.csv", "log.csv.tmp")):
        started = True
        break
    time.sleep(0.05)
check(started, f"{victim} started in its task")
run(["scancel", f"{jobs['array']}_{victim_task}"])
wait_for([jobs["array"]], "the faults study")
check(not os.path.exists(os.path.join(pdir, "row.csv")) and not os.path.exists(os.path.join(pdir, "summary.json")),
      "the cancelled point left no finished output")
st = run([ramppi, "study", "--status", SF]).stdout
print(st)
check("4 points: 1 done, 0 running, 3 failed, 0 pending" in st, "--status: 1 done, 3 failed")
check(f"failed   {victim}: task {jobs['array']}_{victim_task} ended" in st, "--status: the cancelled task named")
check("setting-bad_seed-1: could not run:" in st and "alpha = 1.5" in st, "--status: the bad points with their error")
wait_for([jobs["collect"]], "the first collect job")
resub = run([ramppi, "study", faults, "--out", SF, "--executor", "slurm", "--time", "00:05:00"]).stdout
print(resub.strip())
check("1 done before, 3 to run" in resub, "submitted again: the 3 points not finished")
again_tasks = sorted(sum(task_lines(SF, 2), []))
check(again_tasks == sorted([victim, "setting-bad_seed-1", "setting-bad_seed-2"]),
      f"the second array runs only those: {again_tasks}")
jobs2 = jobs_of(SF, 2)
wait_for([jobs2["array"], jobs2["collect"]], "the resubmission")
fh, frows = masked(read(os.path.join(SF, "results.csv")))
lfh, lfrows = masked(read(os.path.join(LF, "results.csv")))
check(sorted(frows) == sorted(lfrows) and all(len(v) == 1 for v in frows.values()),
      f"faults results.csv: one row per point, none lost or doubled ({sorted(frows)})")
for pid in ("setting-good_seed-1", victim):
    check(frows.get(pid) == lfrows.get(pid), f"{pid}: the same row as the local executor")
check(frows.get("setting-bad_seed-1", [[""]])[0][-1].startswith("error: "), "the bad point's row holds its error")

# ---- 3. issue 26: a '%' in --out, a local study beside a queued array, a broken SLURM_CONF
P = os.path.join(work, "at50%a")
run([ramppi, "study", tiny, "--out", P, "--executor", "slurm", "--points-per-task", "4",
     "--time", "00:05:00"])
jobs3 = jobs_of(P, 1)
wait_for([jobs3["array"], jobs3["collect"]], "the study in a folder with a '%'")
check(os.path.exists(os.path.join(P, "slurm", "submit-1", "task-0.out")),
      "'%' in --out: the task's output in its own folder (%% in #SBATCH --output)")
prows = masked(read(os.path.join(P, "results.csv")))[1] if os.path.exists(os.path.join(P, "results.csv")) else {}
check(prows == lrows, "'%' in --out: the points ran, the same rows as the local executor")
busy = write("busy.toml", """
[study]
base = "long.toml"
seeds = [5]
""")
B = os.path.join(work, "busy")
run([ramppi, "study", busy, "--out", B, "--executor", "slurm", "--time", "00:05:00"])
jobs4 = jobs_of(B, 1)
twice = run([ramppi, "study", busy, "--out", B, "--quiet", "--no-plot"], check=False)
check(twice.returncode == 2 and "a second study in this folder would run its points again" in twice.stderr,
      f"a local study beside the queued array is refused (exit {twice.returncode}): {twice.stderr.strip()}")
run(["scancel", jobs4["array"], jobs4["collect"]], check=False)
wait_for([jobs4["array"], jobs4["collect"]], "the cancelled busy study")
bad_conf = write("bad_slurm.conf", "ClusterName=x\nSlurmctldHost=nohost\nSlurmctldPort=16999\n")
t0 = time.monotonic()
st = subprocess.run([ramppi, "study", "--status", S], env=dict(env, SLURM_CONF=bad_conf),
                    capture_output=True, text=True, timeout=120)
t_bad = time.monotonic() - t0
check(st.returncode == 0 and "states from the files only: " in st.stdout and
      ("squeue failed" in st.stdout or "squeue did not answer within 20 s" in st.stdout) and
      "no squeue or sacct here" not in st.stdout,
      f"--status with a broken SLURM_CONF names squeue's failure ({t_bad:.1f} s): "
      f"{st.stdout.splitlines()[1] if len(st.stdout.splitlines()) > 1 else st.stdout}")

print(f"times: local executor {t_local:.1f} s; the same study on Slurm {t_slurm_study:.1f} s "
      f"(waiting {t_wait:.1f} s); whole test {time.monotonic() - t_start:.1f} s "
      f"(Slurm start {t_slurm - t_start:.1f} s)")
if failures:
    print(f"FAILED: {len(failures)} checks: {failures}")
    sys.exit(1)
shutil.rmtree(work, ignore_errors=True)
print("passed")
