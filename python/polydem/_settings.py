"""--set assignments from Python values, written as the command line takes them."""


def value_text(value):
    """A Python value as the text after KEY= (booleans as TOML writes them; floats in
    their shortest exact form, so that the run gets the very number given)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(value_text(v) for v in value) + "]"
    return str(value)


def assignments(settings):
    """{"contact.mu": 0.25} -> ["contact.mu=0.25"]; a list of "KEY=VALUE" strings passes."""
    if settings is None:
        return []
    if isinstance(settings, dict):
        return [f"{key}={value_text(value)}" for key, value in settings.items()]
    return [str(s) for s in settings]


def sweep_assignments(settings):
    """{"contact.mu": [0.25, 0.5], "pull.duration": 0.02} -> ["contact.mu=0.25,0.5",
    "pull.duration=0.02"]: a list is an axis of the sweep, a single value goes to every run."""
    if settings is None:
        return []
    if not isinstance(settings, dict):
        return [str(s) for s in settings]
    out = []
    for key, value in settings.items():
        if isinstance(value, (list, tuple)):
            out.append(f"{key}=" + ",".join(value_text(v) for v in value))
        else:
            out.append(f"{key}={value_text(value)}")
    return out
