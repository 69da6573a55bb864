# Side-by-side reference for `granlat bench tradeoff`: SciPy's solve_ivp (DOP853) on the
# identical problem. Harmonic law: a sparse stiffness matrix-vector product (the fastest
# numpy form). Quartic (geometric) law: numpy over the n x n grid, np.roll per bond
# direction. Install: pip install numpy scipy.
# argv: problem_dir repeats tol1,tol2,... ; prints one JSON line per tolerance, then one
# line {"rhs_us": ...} with the microseconds per right-hand-side evaluation.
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
tols = [float(t) for t in sys.argv[3].split(",") if t]
n = int(p["dof"])
side = int(p["side"])
inv_m, gamma = float(p["inv_m"]), float(p["gamma"])
h, omega, phase = float(p["depth"]), float(p["omega"]), float(p["phase"])
beta_a2 = float(p["quartic"]) / float(p["spacing"]) ** 2
y0, t_end, ref = p["y0"], float(p["t_end"]), p["reference"]
scale = np.concatenate([np.ones(n), np.full(n, 1.0 / float(p["omega_max"]))])
K = csr_matrix((p["k_val"], (p["k_row"].astype(np.int64), p["k_col"].astype(np.int64))), shape=(n, n))
a = float(p["spacing"])
# (row offset, column offset, k) of the 8 bond directions; site (ix, iy) at [ix, iy].
dirs = [(1, 0, p["k1"]), (0, 1, p["k1"]), (1, 1, p["k2"]), (1, -1, p["k2"]),
        (-1, 0, p["k1"]), (0, -1, p["k1"]), (-1, -1, p["k2"]), (-1, 1, p["k2"])]

def forces_geometric(u):
    g = u.reshape(side, side, 2)
    ux, uy = g[..., 0], g[..., 1]
    fx = np.zeros_like(ux)
    fy = np.zeros_like(uy)
    for dr, dc, k in dirs:
        # neighbour (ix + dr, iy + dc): roll by −offset
        vx = np.roll(ux, (-dr, -dc), axis=(0, 1))
        vy = np.roll(uy, (-dr, -dc), axis=(0, 1))
        dx = dr * a + vx - ux
        dy = dc * a + vy - uy
        length = np.sqrt(dx * dx + dy * dy)
        s = length - a * np.hypot(dr, dc)
        c = k * s * (1.0 + beta_a2 * s * s) / length
        fx += c * dx
        fy += c * dy
    return np.stack([fx, fy], axis=-1).reshape(n)

if beta_a2 == 0.0:
    def rhs(t, y):
        u, v = y[:n], y[n:]
        acc = -(1.0 + h * np.cos(omega * t + phase)) * inv_m * (K @ u) - gamma * v
        return np.concatenate([v, acc])
else:
    def rhs(t, y):
        u, v = y[:n], y[n:]
        acc = (1.0 + h * np.cos(omega * t + phase)) * inv_m * forces_geometric(u) - gamma * v
        return np.concatenate([v, acc])

def error(y):
    e = (y - ref) * scale
    return float(np.linalg.norm(e) / np.linalg.norm(ref * scale))

for tol in tols:
    times, out = [], None
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = solve_ivp(rhs, (0.0, t_end), y0, method="DOP853", rtol=tol, atol=tol, t_eval=[t_end])
        times.append(time.perf_counter() - t0)
    times.sort()
    print(json.dumps({"tolerance": tol, "seconds": times[len(times) // 2], "error": error(out.y[:, -1]),
                      "rhs_evaluations": int(out.nfev), "scipy": scipy.__version__, "numpy": np.__version__}))

calls = 2000
best = []
for _ in range(max(repeats, 3)):
    t0 = time.perf_counter()
    for i in range(calls):
        rhs(0.01 * i, y0)
    best.append((time.perf_counter() - t0) / calls * 1e6)
best.sort()
print(json.dumps({"rhs_us": best[len(best) // 2]}))
