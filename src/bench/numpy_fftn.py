# Side-by-side reference for `granlat bench fft3`: numpy.fft.fftn on the same real
# stack (T x H x W float64, from .npy). argv: stack.npy repeats probe.npy
# probe.npy holds (t, y, x) triples whose transform values are returned for a check.
import json, sys, time
import numpy as np
a = np.load(sys.argv[1])
repeats = int(sys.argv[2])
probe = np.load(sys.argv[3]).astype(int).reshape(-1, 3)
times = []
for _ in range(repeats):
    t = time.perf_counter()
    f = np.fft.fftn(a)
    times.append(time.perf_counter() - t)
times.sort()
vals = [[float(f[i, j, k].real), float(f[i, j, k].imag)] for i, j, k in probe]
print(json.dumps({"seconds": times[len(times) // 2], "numpy": np.__version__, "values": vals}))
