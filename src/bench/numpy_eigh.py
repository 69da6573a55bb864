# Side-by-side reference for `granlat bench eigen`: LAPACK's symmetric eigensolver
# (numpy.linalg.eigvalsh / eigh, i.e. dsyevd through OpenBLAS) on the same matrix.
# argv: matrix.npy repeats eigenvalues_out.npy ; prints one JSON line.
import json, sys, time
import numpy as np

matrix = np.load(sys.argv[1])
repeats = int(sys.argv[2])

def median_seconds(f):
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        out = f(matrix)
        times.append(time.perf_counter() - t)
    times.sort()
    return times[len(times) // 2], out

t_vals, w = median_seconds(np.linalg.eigvalsh)
t_vecs, _ = median_seconds(np.linalg.eigh)
np.save(sys.argv[3], w)
try:
    from threadpoolctl import threadpool_info
    blas = "; ".join(f"{i['internal_api']} {i['version']} ({i['num_threads']} threads)" for i in threadpool_info())
except Exception:
    cfg = np.__config__.CONFIG if hasattr(np.__config__, "CONFIG") else {}
    blas = str(cfg.get("Build Dependencies", {}).get("lapack", {}).get("name", "unknown"))
print(json.dumps({"numpy": np.__version__, "blas": blas,
                  "eigvalsh_s": t_vals, "eigh_s": t_vecs}))
