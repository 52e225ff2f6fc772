r"""The seen-only memory's decay against its time constant `CrossingParams.seen_tau`.

Runs the four-leg report's seen-only memory conditions (`memory_removed`, the bar
sunk when RF's toe is 15 cm from it, before any fore leg reached it, then a pause of
0, 1, 2, 5 or 10 s; `stepover_suite.studies.four_legs.MEMORY_CONDITIONS`) once per
value of `--taus`, each into DIR/tau<τ>/, every repeat's learner starting from the
one the same repeat of the report's `MEMORY_SOURCE` trained (run once, into
DIR/cross_random_psl_n10000, with the default τ), and prints per τ and pause, over
every trial (`four_legs.pause_summary`):
- the share of hind steps over the bar's old place that the memory made high swings,
  and the bar's median strength exp(−age/τ) when they were chosen;
- the hind step's height over the place and its ratio to the leg's ordinary swing;
- LF's step over the place.

  python benchmarks/seen_decay.py --output_dir=DIR [--taus=1,2,4,8] [--seed=50] \
      [--repeats=1] [--workers=2] [--scale=1]

A run directory already made is resumed (its repeats kept), so the command can be
repeated with more τ values.
"""

import dataclasses
import os

from absl import app
from absl import flags

from stepover_suite.runner import batch as run_lib
from stepover_suite.studies import four_legs

_OUT = flags.DEFINE_string("output_dir", None, "Where the run directories go.")
_TAUS = flags.DEFINE_list("taus", ["1", "2", "4", "8"], "seen_tau values, s.")
_SEED = flags.DEFINE_integer("seed", 50, "Root seed (50-52: tuning).", lower_bound=0)
_REPEATS = flags.DEFINE_integer("repeats", 1, "Repeats per condition.", lower_bound=1)
_SCALE = flags.DEFINE_float("scale", 1.0, "Fraction of every condition's trials (a "
                            "quick look).", lower_bound=0.001, upper_bound=1.0)
_WORKERS = flags.DEFINE_integer("workers", os.cpu_count() or 1, "Parallel repeats.",
                                lower_bound=1)
SEEN = tuple(name for name, (lower, _) in four_legs.MEMORY_CONDITIONS.items()
             if lower == "before_fore")


def _taus(values):
  """The τ values (s) of `--taus`; a one-line error for anything but numbers > 0."""
  out = []
  for v in values:
    try:
      tau = float(v)
    except ValueError:
      tau = float("nan")
    if not tau > 0:
      raise app.UsageError(f"--taus takes times in s > 0 (inf: no decay), got {v!r}.")
    out.append(tau)
  return out


def experiments(taus, repeats, seed, scale=1.0):
  """The learners' source run, then the seen-only conditions of the four-leg report
  once per τ (`tau<τ>/<name>`)."""
  every = four_legs.experiments(repeats, seed, scale)
  source = [e for e in every if e.name == four_legs.MEMORY_SOURCE]
  return source + [dataclasses.replace(
      e, name=f"tau{tau:g}/{e.name}",
      spec=dataclasses.replace(e.spec, crossing_params=f"seen_tau={tau:g}"))
      for tau in taus for e in every if e.name in SEEN]


def main(argv):
  del argv
  if not _OUT.value:
    raise app.UsageError("--output_dir is required.")
  taus = _taus(_TAUS.value)
  run_lib.run_study(experiments(taus, _REPEATS.value, _SEED.value, _SCALE.value),
                    _OUT.value, _WORKERS.value)
  print(f"seen only, seed {_SEED.value}, {_REPEATS.value} repeat(s), learners trained "
        f"by {four_legs.MEMORY_SOURCE}; every trial")
  print("τ_seen | pause | hind steps | hind high swings (their strength) | hind over "
        "the place | hind ratio | LF over the place (its ordinary swing)")
  for tau in taus:
    s = four_legs.pause_summary(os.path.join(_OUT.value, f"tau{tau:g}"))
    for r in s.itertuples():
      print(f"{tau:g} s | {r.pause_s:g} s | {r.hind_steps} | "
            f"{100 * r.hind_high_share:.0f}% ({four_legs.num_text(r.hind_strength)}) | "
            f"{four_legs.mm_text(r.hind_over_m)} | {r.hind_ratio:.2f} | "
            f"{four_legs.mm_text(r.LF_over_m)} ({four_legs.mm_text(r.LF_swing_m)})")


if __name__ == "__main__":
  app.run(main)
