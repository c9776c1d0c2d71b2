"""Bad friction coefficients for LIGGGHTS' 'tangential stickslip' stop the
run with an ERROR that names the property (in.smoke, one line changed)."""
import pytest

from liggghts_helpers import HERE

DECK = (HERE / "in.smoke").read_text()
MUD = "coefficientFrictionDynamic peratomtypepair 1 0.5"
MUS_LINE = next(l for l in DECK.splitlines() if "property/global coefficientFriction " in l)
MUD_LINE = next(l for l in DECK.splitlines() if MUD in l)

# name: (the deck's line, its replacement, what the error line must name)
CASES = {
    "mud_above_mus": (MUD, MUD.replace("0.5", "0.7"), "coefficientFrictionDynamic"),
    "mud_negative": (MUD, MUD.replace("0.5", "-0.1"), "coefficientFrictionDynamic"),
    "mud_missing": (MUD_LINE, "", "coefficientFrictionDynamic"),
    "mus_missing": (MUS_LINE, "", "coefficientFriction "),
    "mus_negative": (MUS_LINE, MUS_LINE.replace(" 0.5", " -0.1"), "coefficientFriction 1 1 = -0.1"),
}


@pytest.mark.parametrize("name", CASES)
def test_bad_friction_coefficient_is_refused(liggghts, run, workdir, name):
    old, new, needle = CASES[name]
    assert DECK.count(old) == 1, f"in.smoke no longer has exactly one {old!r}"
    deck = workdir / f"in.{name}"
    deck.write_text(DECK.replace(old, new))
    result = run(liggghts, deck, name, check=False)
    line = result.error_line()
    print(f"{name}: exit {result.returncode}: {line}")
    assert result.returncode != 0
    assert line is not None and needle in line, result.output[-2000:]
