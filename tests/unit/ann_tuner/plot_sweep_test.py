"""ann_tuner/plot_sweep.py (issue 34, friction 7): a metric without numbers is said as shoal, with
the runs' reason; every plot has a title and a y range that does not blow a 0.1 mm difference up
to the whole axis."""
import csv
import json
import os
import subprocess
import sys
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
SCRIPT = os.path.join(HERE, "..", "..", "..", "ann_tuner", "plot_sweep.py")
sys.path.insert(0, os.path.dirname(SCRIPT))

import plot_sweep  # noqa: E402


def write_sweep(folder, rows, statuses):
    with open(os.path.join(folder, "sweep.json"), "w") as f:
        json.dump({"grids": [{"key": "comms.latency_s"}], "seeds": 2}, f)
    with open(os.path.join(folder, "summary.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    with open(os.path.join(folder, "results.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=["run", "status"])
        w.writeheader()
        w.writerows({"run": i, "status": s} for i, s in enumerate(statuses))


class PlotSweepTest(unittest.TestCase):
    def test_no_numbers_is_said_with_the_runs_reason(self):
        with tempfile.TemporaryDirectory() as folder:
            rows = [{"comms.latency_s": x, "delta.mean": "", "delta.ci95": ""} for x in ("0", "2")]
            write_sweep(folder, rows, ["no_passage"] * 4)
            proc = subprocess.run([sys.executable, SCRIPT, folder, "delta"], capture_output=True, text=True,
                                  timeout=120)
            self.assertEqual(proc.returncode, 0, proc.stderr)
            self.assertIn("shoal sweep: no plot of delta", proc.stderr)
            self.assertIn("every run ended no_passage (4 no_passage)", proc.stderr)
            self.assertNotIn("plot_sweep.py", proc.stderr)
            self.assertFalse(os.path.exists(os.path.join(folder, "plots", "delta.png")))

    def test_a_tiny_difference_does_not_fill_the_axis(self):
        bottom, top = plot_sweep.y_limits([1.0, 1.0001], [1.0, 1.0001])
        self.assertGreaterEqual(top - bottom, 0.1)  # 10 % of the values, not 0.1 mm
        self.assertLess(bottom, 1.0)
        self.assertGreater(top, 1.0001)
        # A real spread keeps its own range (with a margin).
        bottom, top = plot_sweep.y_limits([0.0, 2.0], [1.0, 3.0])
        self.assertAlmostEqual(top - bottom, 3.3)
        # Every value 0: a small fixed span.
        bottom, top = plot_sweep.y_limits([0.0], [0.0])
        self.assertGreater(top, bottom)

    def test_a_plot_has_its_title(self):
        with tempfile.TemporaryDirectory() as folder:
            rows = [{"comms.latency_s": x, "delta.mean": y, "delta.ci95": "0.01"}
                    for x, y in (("0", "0.5"), ("2", "0.6"))]
            write_sweep(folder, rows, ["ok"] * 4)
            fig = plot_sweep.figure(rows, ["comms.latency_s"], "delta", title="sweep s: delta against x")
            self.assertEqual(fig.axes[0].get_title(), "sweep s: delta against x")
            bottom, top = fig.axes[0].get_ylim()
            self.assertLess(bottom, 0.49)
            self.assertGreater(top, 0.61)
            plot_sweep.plt.close(fig)
            out = os.path.join(folder, "delta.png")
            self.assertTrue(plot_sweep.plot(rows, ["comms.latency_s"], "delta", out))
            self.assertGreater(os.path.getsize(out), 0)


if __name__ == "__main__":
    unittest.main()
