"""What filming a trial costs: ms per rendered frame and the filmed trial's wall time
against the same trial unfilmed, at the default size and frame rate and at others.

  python benchmarks/video_cost.py [--trial_seconds=6] [--sizes=240x320,320x480]
      [--fps=15,30]

Needs the `video` extra and an offscreen OpenGL (EGL, or else OSMesa). It prints, per
size and frame rate, the cost per frame and the filmed/unfilmed ratio of one walk of
`--trial_seconds` simulated seconds; the progress line's estimate of the time left
weighs filmed trials by what the first one cost (`runner.progress`).
"""

import os
import tempfile
import time

from absl import app
from absl import flags

from stepover_suite import controllers
from stepover_suite import suite
from stepover_suite.runner import video
from stepover_suite.suite import rendering

_SECONDS = flags.DEFINE_float("trial_seconds", 6.0, "Simulated seconds of the walk.")
_SIZES = flags.DEFINE_list("sizes", ["240x320", "320x480"], "Frame sizes, HxW.")
_FPS = flags.DEFINE_list("fps", ["15", "30"], "Frames per simulated second.")


def _walk(recorder=None):
  env = suite.load("stepover", "walk", task_kwargs={"random": 0, "distance": 10.0})
  ctrl = controllers.make("cpg", env)
  ts = env.reset()
  ctrl.begin_trial()
  steps = int(_SECONDS.value / env.control_timestep())
  writer = recorder.open(0, env) if recorder is not None else None
  start = time.perf_counter()
  for _ in range(steps):
    ts = env.step(ctrl.step(ts))
    if ts.last():
      raise RuntimeError(f"the walk ended before {_SECONDS.value:g} s: {env.task}")
    if writer is not None:
      writer.frame(env.physics)
  if writer is not None:
    writer.close()
  return time.perf_counter() - start


def main(argv):
  del argv
  print(f"offscreen backend: {rendering.ensure_offscreen()}")
  plain = min(_walk() for _ in range(2))
  print(f"unfilmed walk of {_SECONDS.value:g} s: {plain:.2f} s wall")
  print(f"{'size':>9s} {'fps':>4s} {'frames':>6s} {'ms/frame':>9s} {'filmed s':>9s} "
        f"{'ratio':>6s}")
  for size in _SIZES.value:
    height, width = (int(v) for v in size.split("x"))
    for fps in (float(f) for f in _FPS.value):
      with tempfile.TemporaryDirectory() as tmp:
        recorder = video.TrialRecorder({0}, tmp, fps=fps, size=(height, width))
        filmed = _walk(recorder)
        frames = int(round(_SECONDS.value * fps))
        size_mb = os.path.getsize(recorder.paths[0]) / 1e6
      per_frame = 1000.0 * (filmed - plain) / max(frames, 1)
      print(f"{size:>9s} {fps:4.0f} {frames:6d} {per_frame:9.1f} {filmed:9.2f} "
            f"{filmed / plain:6.2f}  ({size_mb:.1f} MB)")


if __name__ == "__main__":
  app.run(main)
