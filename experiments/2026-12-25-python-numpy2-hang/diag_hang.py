"""Diagnoses the Python hang of a device run: runs the re-entrancy test's child script, and if it
is still running after 20 s prints every thread's kernel state (/proc), native stacks (gdb or
eu-stack where the machine has one) and Python stacks (faulthandler on SIGABRT)."""
import os, shutil, signal, subprocess, sys, time, textwrap
src = os.environ["RAMPPI_SOURCE_DIR"]
cvar = os.path.join(src, "configs/examples/risk_cvar.toml")
small = {"controller.samples": 64, "controller.rollouts": 16, "controller.horizon": 12}
variants = {
 "import_only": "print('imported')",
 "construct": "c = ramppi.Controller.from_dict(cfg, base_dir=base); print('constructed')",
 "compute": "c = ramppi.Controller.from_dict(cfg, base_dir=base); c.compute(np.zeros(4)); print('computed')",
 "thread_reader": """
reader_done = threading.Event()
got, started = [], []
def read():
    got.append(c.mean_sequence.shape)
    reader_done.set()
def cost(x, u, k, p):
    if not started:
        started.append(threading.Thread(target=read))
        started[0].start()
        reader_done.wait(1)
    return np.zeros(len(x))
ramppi.register_cost("py_slow", cost)
cfg["cost"].append({"plugin": "py_slow"})
c = ramppi.Controller.from_dict(cfg, base_dir=base)
c.compute(np.zeros(4))
reader_done.wait(30)
print("read", got)
""",
 "reentrant": """
def cost(x, u, k, p):
    c.iteration
    return np.zeros(len(x))
ramppi.register_cost("py_reentrant", cost)
cfg["cost"].append({"plugin": "py_reentrant"})
c = ramppi.Controller.from_dict(cfg, base_dir=base)
try:
    c.compute(np.zeros(4)); print("no error")
except ramppi.PluginError as e:
    print("PluginError", str(e))
""",
}
for name, body in variants.items():
    script = textwrap.dedent(f"""
        import faulthandler, signal
        faulthandler.enable()
        print('child start', flush=True)
        import sys, threading, numpy as np, ramppi, tomllib
        print('ramppi imported', flush=True)
        with open({cvar!r}, "rb") as f:
            cfg = tomllib.load(f)
        cfg["controller"].update({{k.split(".")[1]: v for k, v in {small!r}.items()}})
        base = {os.path.dirname(cvar)!r}
    """) + textwrap.dedent(body)
    t0 = time.time()
    p = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        out, err = p.communicate(timeout=20)
        print(f"== {name}: rc {p.returncode} in {time.time()-t0:.2f} s\n{out}{err[-3000:]}", flush=True)
        continue
    except subprocess.TimeoutExpired:
        pass
    print(f"== {name}: HUNG after 20 s (pid {p.pid})", flush=True)
    for t in sorted(os.listdir(f"/proc/{p.pid}/task")):
        d = f"/proc/{p.pid}/task/{t}"
        def rd(f):
            try: return open(f"{d}/{f}").read().strip()
            except Exception as e: return f"({e})"
        print(f"  tid {t} comm={rd('comm')} wchan={rd('wchan')} syscall={rd('syscall')[:60]}")
        print("   kstack:", rd("stack").replace("\n", " | ")[:400])
    for tool, args in (("gdb", ["-batch", "-p", str(p.pid), "-ex", "thread apply all bt 30"]),
                       ("eu-stack", ["-p", str(p.pid)])):
        if shutil.which(tool):
            r = subprocess.run([tool] + args, capture_output=True, text=True, timeout=60)
            print(f"  --- {tool}\n{r.stdout[-12000:]}\n{r.stderr[-2000:]}")
            break
    else:
        print("  no gdb or eu-stack here")
    p.send_signal(signal.SIGABRT)
    out, err = p.communicate(timeout=20)
    print(f"  stdout: {out}\n  stderr (python stacks):\n{err[-6000:]}", flush=True)
