#!/usr/bin/env python3
"""Times the README's pendulum example (`switchdyn demo`) end to end in Python beside the CLI.

The Python run does what the demo does: simulate 400 frames, fit the first half (S=2, K=2, lags
1,2: the defaults), infer the second half under the smoothed and the filtered protocol. It also
writes the model file and checks that it is the demo's, byte for byte. The CLI's time is the
wall time of `switchdyn demo` as a process (start-up, CSV and JSON outputs included); the
Python time is that of the calls in an interpreter that has already imported switchdyn
(the import is timed apart).

    PYTHONPATH=build/python python3 bench/python_pendulum.py [--cli build/tools/switchdyn] [--repeats 5]
"""

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cli", default=os.path.join(os.path.dirname(__file__), "..", "build", "tools", "switchdyn"))
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()

    start = time.perf_counter()
    import switchdyn
    import_seconds = time.perf_counter() - start

    with tempfile.TemporaryDirectory() as work:
        cli_times = []
        for i in range(args.repeats):
            out = os.path.join(work, f"demo{i}")
            start = time.perf_counter()
            subprocess.run([args.cli, "demo", "--out", out], check=True, capture_output=True)
            cli_times.append(time.perf_counter() - start)

        python_times, fit_times = [], []
        for i in range(args.repeats):
            start = time.perf_counter()
            pendulum = switchdyn.simulate_pendulum()
            half = pendulum.data.shape[0] // 2
            train = switchdyn.Motion(pendulum.data[:half], pendulum.columns, pendulum.fps, name="pendulum_train")
            test = switchdyn.Motion(pendulum.data[half:], pendulum.columns, pendulum.fps, name="pendulum_test")
            model = switchdyn.fit([train])
            fitted = time.perf_counter()
            smoothed = model.infer([test], protocol="smoothed")
            filtered = model.infer([test], protocol="filtered")
            python_times.append(time.perf_counter() - start)
            fit_times.append(fitted - start)
        model_path = os.path.join(work, "python.sdm")
        model.save(model_path)
        with open(model_path, "rb") as a, open(os.path.join(work, "demo0", "model.sdm"), "rb") as b:
            same = a.read() == b.read()

    print(f"pendulum example (README: switchdyn demo), median of {args.repeats} runs")
    print(f"  CLI    switchdyn demo (process)          {statistics.median(cli_times):.3f} s")
    print(f"  Python simulate + fit + infer x2         {statistics.median(python_times):.3f} s "
          f"(fit {statistics.median(fit_times):.3f} s; import switchdyn {import_seconds:.3f} s, once)")
    print(f"  smoothed prediction NRMSE {smoothed.metrics['overall']['prediction_nrmse']:.4f}%, "
          f"filtered {filtered.metrics['overall']['prediction_nrmse']:.4f}%")
    print(f"  model file identical to the demo's: {'yes' if same else 'NO'}")
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
