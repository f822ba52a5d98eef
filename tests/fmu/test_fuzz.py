"""A seeded fuzz of the FMUs through fmpy, as an importer nobody here wrote might drive them: random values
(start values, declared bounds, just beyond them, NaN, anything between) for random variables in random
order, a random stop time, random steps (also 0, negative, past the stop time), in both FMI versions.
Every call returns OK, Warning or Error; every Error comes with a logged sentence; a refused call changes
nothing that is read back; no crash, no non-finite output."""
import math
import random

import numpy as np
import pytest

from fmu import harness as H

pytestmark = pytest.mark.fmu
N_CASES = 105


def candidates(v, rng):
    vals = []
    if v.start is not None:
        vals.append(v.start)
    for b, d in ((v.min, -math.inf), (v.max, math.inf)):
        if b is not None:
            vals += [float(b), float(np.nextafter(float(b), d))]
    vals += [float("nan"), rng.uniform(-1.0, 1.0), rng.uniform(0.0, 0.2)]
    return vals


def coerce(v, x):
    if v.type == "Boolean":
        return bool(x) if not (isinstance(x, float) and math.isnan(x)) else True
    if v.type in ("Real", "Float64"):
        return float(x)
    if isinstance(x, float) and not math.isfinite(x):
        return 0
    return int(round(float(x))) if not isinstance(x, str) else int(x)


def attempt(s, f, *args, **kw):
    """One call: returns True if it succeeded; a refusal must come with a logged sentence."""
    n = len(s.messages)
    try:
        f(*args, **kw)
        return True
    except H.FmiCallError:
        assert len(s.messages) > n and all(m.strip() for m in s.messages[n:]), "an error without a sentence"
        return False


@pytest.mark.parametrize("version", [2, 3])
def test_fuzz_no_crash_every_error_has_a_sentence(version):
    rng = random.Random(20261213 + version)
    md = H.unzipped(version)[1]
    settable = [v for v in md.modelVariables if v.causality in ("parameter", "input")]
    outputs = [v.name for v in md.modelVariables if v.causality == "output"]
    counts = {"init_ok": 0, "init_refused": 0, "steps_ok": 0, "steps_refused": 0}
    n_cases = (N_CASES + 1) // 2 if version == 2 else N_CASES // 2      # 53 + 52 = 105
    for case in range(n_cases):
        s = H.Slave(version, name=f"fuzz{case}")
        for v in rng.sample(settable, rng.randint(0, len(settable))):
            value = coerce(v, rng.choice(candidates(v, rng)))
            before = s.get(v.name)
            if not attempt(s, s.set, **{v.name: value}):
                after = s.get(v.name)
                assert after == before or (isinstance(after, float) and math.isnan(after) and math.isnan(before))
        stop = rng.choice([None, rng.uniform(0.0, 20.0)])
        try:
            s.init(stop_time=stop)
            counts["init_ok"] += 1
        except H.FmiCallError as e:
            assert str(e).strip()
            counts["init_refused"] += 1
            s.free()
            continue
        for _ in range(rng.randint(1, 12)):
            h = rng.choice([0.0, -0.1, rng.uniform(1e-6, 0.1), rng.uniform(0.1, 10.0), 25.0])
            if rng.random() < 0.2:
                inp = rng.choice([v for v in settable if v.causality == "input"])
                attempt(s, s.set, **{inp.name: coerce(inp, rng.choice(candidates(inp, rng)))})
            t_before = s.t
            if attempt(s, s.step, h):
                counts["steps_ok"] += 1
                o = s.outputs()
                assert all(math.isfinite(o[k]) for k in outputs if k in o), o
            else:
                counts["steps_refused"] += 1
                s.t = t_before
                if h > 0 and (stop is None or t_before + h <= stop):
                    break          # a refused step in range (e.g. too many turning points) ends the case
        s.free()
    print(f"fuzz FMI {version}: {n_cases} cases, {counts}")
    # the fuzz reached every branch: accepted and refused initialisations and steps
    assert all(n > 0 for n in counts.values()), counts
