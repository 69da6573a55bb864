# Side-by-side reference for `granlat bench peaks`: trackpy.locate on the same rendered
# frames, with its parameters tuned to find every peak. Install: pip install trackpy.
# argv: frames_dir truth.npy diameter separation ; prints one JSON line.
import glob, json, os, sys, time, warnings
import numpy as np
warnings.filterwarnings("ignore")
import trackpy as tp
from PIL import Image
files = sorted(glob.glob(os.path.join(sys.argv[1], "*.png")))
truth = np.load(sys.argv[2])          # (frames, sites, 2) pixel positions (x, y)
diameter, separation = int(sys.argv[3]), float(sys.argv[4])
frames = [np.array(Image.open(f)).astype(float) for f in files]
tp.quiet()
tp.locate(frames[0], diameter, separation=separation, preprocess=True)  # warm-up
times, errs, found = [], [], 0
for k, img in enumerate(frames):
    t = time.perf_counter()
    f = tp.locate(img, diameter, separation=separation, preprocess=True, minmass=0.2 * np.percentile(img, 99.9) * diameter)
    times.append(time.perf_counter() - t)
    pts = f[["x", "y"]].to_numpy()
    tr = truth[k]
    for p in pts:
        d = np.hypot(tr[:, 0] - p[0], tr[:, 1] - p[1])
        j = np.argmin(d)
        if d[j] < 2.0:
            errs.append(((p[0] - tr[j, 0]) ** 2 + (p[1] - tr[j, 1]) ** 2) / 2.0)
            found += 1
times.sort()
print(json.dumps({"seconds_per_frame": times[len(times) // 2], "rms_px": float(np.sqrt(np.mean(errs))) if errs else None,
                  "found": found, "expected": int(truth.shape[0] * truth.shape[1]), "trackpy": tp.__version__}))
