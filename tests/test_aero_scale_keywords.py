"""The flight software asks the guidance for the estimated aero scales only if its
``resolve`` takes them; the signature is read once per function (issue 20's profile:
``inspect.signature`` at every guidance step was 0.3 ms)."""

from rlv_igc.simulation.sensing import accepts_aero_scales


def test_the_aero_scale_check_reads_each_signature_once():
    class Takes:
        def resolve(self, t, x, *, lift_scale=1.0, drag_scale=1.0):
            pass

    class Refuses:
        def resolve(self, t, x):
            pass

    class Attribute:
        def __init__(self):
            self.resolve = lambda t, x, lift_scale=1.0, drag_scale=1.0: None

    assert accepts_aero_scales(Takes()) and accepts_aero_scales(Takes())
    assert not accepts_aero_scales(Refuses())
    assert accepts_aero_scales(Attribute())
    assert not accepts_aero_scales(object())
