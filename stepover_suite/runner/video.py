"""Videos of chosen trials: offscreen rendering, one mp4 per trial (an optional extra).

```python
recorder = video.TrialRecorder({3, 10}, "runs/n6/videos", repeat=0)
experiment.run_trials(env, ctrl, recorder=recorder)   # writes repeat00000_trial00003.mp4 …
```

Rendering needs an offscreen OpenGL backend: `rendering.ensure_offscreen()` loads EGL
(or else OSMesa) when the first trial is filmed, and says in one line what to install
if neither starts. The mp4 is written by imageio's ffmpeg plugin:
`pip install "stepover_suite[video]"`.
Rendering reads the physics and never changes it, so a recorded trial's rows are those
of an unrecorded one (tests/test_video.py).
"""

import os

from stepover_suite.suite import rendering

DEFAULT_FPS = 15.0        # frames per simulated second (rounded to whole control steps)
DEFAULT_SIZE = (240, 320)  # (height, width), pixels (benchmarks/video_cost.py)


def parse_trials(text):
  """'3,10,12' → {3, 10, 12}: trial indices of every repeat (0 is the opening walk).

  Raises:
    ValueError: for anything but comma-separated integers >= 0.
  """
  if text is None or not str(text).strip():
    return frozenset()
  try:
    trials = frozenset(int(v) for v in str(text).split(","))
  except ValueError:
    raise ValueError(f"video trials must be comma-separated trial numbers (0 = the "
                     f"opening walk), got {text!r}.") from None
  if any(t < 0 for t in trials):
    raise ValueError(f"video trial numbers must be >= 0, got {text!r}.")
  return trials


class TrialRecorder:
  """Writes an mp4 of each chosen trial of one repeat, seen by the tracking camera."""

  def __init__(self, trials, directory, repeat=0, fps=DEFAULT_FPS, size=DEFAULT_SIZE,
               camera=None):
    """Args:
      trials: trial indices to record (a set of ints, or the text of `parse_trials`).
      directory: where the mp4 files go (created).
      repeat: the repeat number, part of each file's name.
      fps: frames per simulated second.
      size: (height, width) of the frames, pixels.
      camera: full MJCF name of a camera (default: the quadruped's tracking camera).
    """
    self.trials = parse_trials(trials) if isinstance(trials, str) else frozenset(trials)
    if not (fps > 0):
      raise ValueError(f"fps must be positive, got {fps!r}.")
    self.directory, self.repeat, self.fps = directory, int(repeat), float(fps)
    self.size, self.camera = tuple(int(v) for v in size), camera
    self.paths = []

  def wants(self, trial):
    return trial in self.trials

  def path(self, trial):
    return os.path.join(self.directory, f"repeat{self.repeat:05d}_trial{trial:05d}.mp4")

  def open(self, trial, env):
    """A `_Writer` for one trial of `env` (call `frame(physics)` after every step)."""
    try:
      import imageio  # pylint: disable=g-import-not-at-top
    except ImportError:
      raise ImportError("Videos need imageio and imageio-ffmpeg: pip install "
                        "'stepover_suite[video]'") from None
    rendering.ensure_offscreen()
    os.makedirs(self.directory, exist_ok=True)
    every = max(1, int(round(1.0 / (self.fps * env.control_timestep()))))
    path = self.path(trial)
    self.paths.append(path)
    writer = imageio.get_writer(path, fps=1.0 / (every * env.control_timestep()),
                                macro_block_size=16)
    camera = self.camera or env.task.walker.tracking_camera.full_identifier
    return _Writer(writer, every, self.size, camera, env.physics)


class _Writer:
  """Renders every `every`-th control step into an open imageio writer."""

  def __init__(self, writer, every, size, camera, physics):
    self._writer, self._every, self._size, self._camera = writer, every, size, camera
    self._count = 0
    self.frame(physics)

  def frame(self, physics):
    if self._count % self._every == 0:
      height, width = self._size
      try:
        image = physics.render(height, width, camera_id=self._camera)
      except Exception as e:  # pylint: disable=broad-except
        self._writer.close()
        raise rendering.render_error(e) from None
      self._writer.append_data(image)
    self._count += 1

  def close(self):
    self._writer.close()
