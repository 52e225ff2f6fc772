"""Re-measures psl's unit, the nominal stride of every gait, against the shipped table.

For each gait and physics timestep, walks the `cpg` controller at nominal μ without
noise (`gait_report.nominal_stride`) and prints the measured stride beside the one in
`stepover_suite/calibration.json`, with their difference. `--write` replaces the
table's entries with the measurements (do this when the robot, the CPG's posture or
the stride definition changes, and commit the table).

  python benchmarks/nominal_stride.py [--physics_timesteps=0.004,0.002] [--write]
"""



import json

from absl import app
from absl import flags

from stepover_suite.common import calibration
from stepover_suite.studies import gait_report
from stepover_suite.common import gaits

_TIMESTEPS = flags.DEFINE_list("physics_timesteps", ["0.004", "0.002"],
                               "Physics timesteps to measure, s.")
_WRITE = flags.DEFINE_bool("write", False, "Write the measurements into the table.")


def main(argv):
  del argv
  table = json.loads(json.dumps(calibration.load_table()))
  strides = table.setdefault("nominal_stride_m", {})
  print(f"{'timestep':>9s} {'gait':8s} {'shipped cm':>11s} {'measured cm':>12s} "
        f"{'diff mm':>8s}")
  worst = 0.0
  for text in _TIMESTEPS.value:
    key = calibration.timestep_key(float(text))
    for gait in gaits.GAITS:
      measured = gait_report.nominal_stride(gait, float(text))
      shipped = strides.get(key, {}).get(gait)
      diff = "" if shipped is None else f"{1000 * (measured - shipped):8.3f}"
      if shipped is not None:
        worst = max(worst, abs(measured - shipped))
      print(f"{key:>9s} {gait:8s} "
            f"{'-' if shipped is None else f'{100 * shipped:.4f}':>11s} "
            f"{100 * measured:12.4f} {diff}")
      strides.setdefault(key, {})[gait] = round(measured, 7)
  print(f"largest |shipped - measured|: {1000 * worst:.3f} mm")
  if _WRITE.value:
    with open(calibration.TABLE_PATH, "w") as f:
      json.dump(table, f, indent=2, sort_keys=True)
      f.write("\n")
    print(f"wrote {calibration.TABLE_PATH}")


if __name__ == "__main__":
  app.run(main)
