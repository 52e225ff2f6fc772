"""The four-leg report's clean crossing: its paw trace and figure, filmed on request."""

import os

import pandas as pd
import pytest

pytest.importorskip("matplotlib")

from stepover_suite.common import constants as names  # pylint: disable=g-import-not-at-top
from stepover_suite.studies import crossing_media  # pylint: disable=g-import-not-at-top

_ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
# A trained learner of the committed four-leg report.
_TRAINED = os.path.join(_ROOT, "docs", "results", "four_legs", "cross_random_psl_n6",
                        "states", "repeat_00000.npz")


def test_without_videos_the_clean_crossing_gives_its_trace_and_figure_only(tmp_path):
  out = str(tmp_path / "media")
  wrote = crossing_media.make(out, seed=3391, initial_state=_TRAINED, videos=False)
  trace = os.path.join(out, "four_legs_paw_trace.csv")
  figure = os.path.join(out, "figures", "four_legs_paw_heights.png")
  assert wrote == [trace, figure]
  assert os.path.getsize(figure) > 0
  assert not os.path.exists(os.path.join(out, "videos"))
  table = pd.read_csv(trace)
  assert set(table["leg"]) == set(names.LEGS)
  # The trace spans the bar: every paw from before it to past it.
  for _, leg in table.groupby("leg"):
    assert leg["toe_past_bar_m"].min() < 0 < leg["toe_past_bar_m"].max()


@pytest.mark.slow
def test_filming_leaves_the_clean_crossing_unchanged(tmp_path):
  filmed = crossing_media.make(str(tmp_path / "filmed"), seed=3391,
                               initial_state=_TRAINED, videos=True)
  plain = crossing_media.make(str(tmp_path / "plain"), seed=3391,
                              initial_state=_TRAINED, videos=False)
  pd.testing.assert_frame_equal(pd.read_csv(filmed[0]), pd.read_csv(plain[0]))
  # Where an offscreen OpenGL is found the two mp4s follow (else the reason is
  # printed and the figure stands alone).
  for path in filmed[2:]:
    path = path.split(" (")[0]
    assert path.endswith(".mp4") and os.path.getsize(path) > 0
