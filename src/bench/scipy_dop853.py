# Side-by-side reference for `granlat bench tradeoff`: SciPy's solve_ivp (DOP853) on the
# identical problem, with a numpy-vectorized right-hand side (sparse stiffness matrix).
# Install: pip install numpy scipy.
# argv: problem_dir repeats tol1,tol2,... ; prints one JSON line per tolerance.
# problem_dir holds k_row/k_col/k_val.npy (stiffness entries, repeated entries add up),
# y0.npy, reference.npy and params.json.
import json, os, sys, time
import numpy as np
import scipy
from scipy.integrate import solve_ivp
from scipy.sparse import csr_matrix

d = sys.argv[1]
p = json.load(open(os.path.join(d, "params.json")))
for name in ("k_row", "k_col", "k_val", "y0", "reference"):
    p[name] = np.load(os.path.join(d, name + ".npy"))
repeats = int(sys.argv[2])
tols = [float(t) for t in sys.argv[3].split(",")]
n = int(p["dof"])
K = csr_matrix((p["k_val"], (p["k_row"].astype(np.int64), p["k_col"].astype(np.int64))), shape=(n, n))
inv_m, gamma = float(p["inv_m"]), float(p["gamma"])
h, omega, phase = float(p["depth"]), float(p["omega"]), float(p["phase"])
y0, t_end, ref = p["y0"], float(p["t_end"]), p["reference"]
scale = np.concatenate([np.ones(n), np.full(n, 1.0 / float(p["omega_max"]))])

def rhs(t, y):
    u, v = y[:n], y[n:]
    a = -(1.0 + h * np.cos(omega * t + phase)) * inv_m * (K @ u) - gamma * v
    return np.concatenate([v, a])

def error(y):
    d = (y - ref) * scale
    return float(np.linalg.norm(d) / np.linalg.norm(ref * scale))

for tol in tols:
    times, out = [], None
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = solve_ivp(rhs, (0.0, t_end), y0, method="DOP853", rtol=tol, atol=tol, t_eval=[t_end])
        times.append(time.perf_counter() - t0)
    times.sort()
    print(json.dumps({"tolerance": tol, "seconds": times[len(times) // 2], "error": error(out.y[:, -1]),
                      "rhs_evaluations": int(out.nfev), "scipy": scipy.__version__, "numpy": np.__version__}))
