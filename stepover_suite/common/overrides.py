"""`name=value` overrides from text: of a frozen dataclass, or of a function's options.

Batch runs (`--params`, `--task_options`) and the benchmarks (`--param`, `--noise`)
take overrides as text; this is where the text becomes typed values, with a clear error
naming what is allowed.
"""

import dataclasses
import enum
import inspect


def split(items):
  """['name=value', ...] from a comma-separated text, a list of them, or None."""
  if items is None:
    return []
  if isinstance(items, str):
    items = items.split(",")
  return [item.strip() for item in items if item and item.strip()]


def _pairs(items, allowed, flag, what):
  out = {}
  for item in split(items):
    name, sep, text = item.partition("=")
    name = name.strip()
    if not sep or name not in allowed:
      raise ValueError(f"{flag} wants name=value with {what}, got {item!r}; allowed: "
                       f"{', '.join(sorted(allowed))}.")
    out[name] = text.strip()
  return out


def _bool(flag, name, text):
  if text.lower() not in ("true", "false"):
    raise ValueError(f"{flag} {name} wants true or false, got {text!r}.")
  return text.lower() == "true"


_READERS = {"int": int, "float": float, "str": str}


def dataclass_from_text(cls, items, flag):
  """A `cls` instance from `name=value` items (the field's type decides the parsing;
  the other fields keep their defaults).

  Raises:
    ValueError: an unknown field, or a value of the wrong type (the dataclass's own
      checks then apply).
  """
  types = {f.name: f.type for f in dataclasses.fields(cls)}
  values = {}
  for name, text in _pairs(items, types, flag, f"a {cls.__name__} field").items():
    kind = types[name] if isinstance(types[name], str) else types[name].__name__
    if isinstance(types[name], type) and issubclass(types[name], enum.Enum):
      values[name] = text  # the dataclass checks it against the enum's values
    elif kind == "bool":
      values[name] = _bool(flag, name, text)
    elif kind in _READERS:
      try:
        values[name] = _READERS[kind](text)
      except ValueError:
        raise ValueError(f"{flag} {name}: cannot read {text!r} as {kind}.") from None
    else:
      raise ValueError(f"{flag} {name} ({kind}) cannot be set from text.")
  return cls(**values)


def dataclass_from(cls, value, what):
  """`value` as a `cls`: itself, or `cls(**value)` from a dict of its fields.

  Raises:
    ValueError: a dict with fields `cls` does not have (naming those it has), or
      anything else (`what` names the option).
  """
  if isinstance(value, cls):
    return value
  if isinstance(value, dict):
    allowed = [f.name for f in dataclasses.fields(cls)]
    unknown = set(value) - set(allowed)
    if unknown:
      raise ValueError(f"Unknown {what} fields {sorted(unknown)}; allowed: {allowed}.")
    return cls(**value)
  raise ValueError(f"{what} must be None, a dict or a {cls.__name__}, got {value!r}.")


def _scalar(flag, name, text):
  """true/false, an int, a float, or the text itself."""
  if text.lower() in ("true", "false"):
    return _bool(flag, name, text)
  for kind in (int, float):
    try:
      return kind(text)
    except ValueError:
      pass
  return text


def options_from_text(function, items, flag, exclude=()):
  """{option: value} for keyword options of `function` from `name=value` items.

  Values are read as true/false, int, float, or else text; `function` checks them.
  A dotted name `option.field` sets one field of a dict-valued option (e.g.
  `terrain.roughness_m=0.003`).

  Raises:
    ValueError: a name that is not one of `function`'s options (or is in `exclude`).
  """
  allowed = [p for p in inspect.signature(function).parameters if p not in exclude]
  dotted = {item.partition("=")[0].strip() for item in split(items)
            if item.partition("=")[0].strip().partition(".")[0] in allowed
            and "." in item.partition("=")[0]}
  out = {}
  for name, text in _pairs(items, set(allowed) | dotted, flag,
                           f"an option of {function.__name__}").items():
    option, _, field = name.partition(".")
    if field:
      nested = out.setdefault(option, {})
      if not isinstance(nested, dict):
        raise ValueError(f"{flag} sets {option} and {name} both; give one.")
      nested[field] = _scalar(flag, name, text)
    elif option in out:
      raise ValueError(f"{flag} sets {option} and its fields both; give one.")
    else:
      out[option] = _scalar(flag, name, text)
  return out


def as_text(items):
  """Canonical text of overrides ('a=1,b=x', sorted by name); None if there are none."""
  pairs = sorted(split(items))
  return ",".join(pairs) or None
