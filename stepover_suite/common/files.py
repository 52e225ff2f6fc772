"""Files written whole or not at all."""

import contextlib
import json
import os


@contextlib.contextmanager
def atomic_path(path):
  """Yields a temporary path beside `path`; on a clean exit it replaces `path` (one
  rename, so a reader sees the old file or the new one, never a part). On an error
  the temporary file is removed and `path` is untouched.

  ```python
  with files.atomic_path("trials.parquet") as tmp:
    table.to_parquet(tmp)
  ```
  """
  tmp = f"{path}.tmp"
  try:
    yield tmp
    os.replace(tmp, path)
  except BaseException:
    if os.path.exists(tmp):
      os.remove(tmp)
    raise


def write_text(path, text):
  """Writes `text` to `path` atomically."""
  with atomic_path(path) as tmp:
    with open(tmp, "w") as f:
      f.write(text)


def write_json(path, value):
  """Writes `value` as indented JSON to `path` atomically."""
  write_text(path, json.dumps(value, indent=2))
