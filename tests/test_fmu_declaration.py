"""One declaration per FMU variable: an adapter declared here is enough to build a working FMU."""
import math
import textwrap
import zipfile

import pytest
from fmpy import read_model_description

from tests.fmu_helpers import OpenFMU

ADAPTER = textwrap.dedent('''
    """A gain: y = k * n * u when enabled; count = steps taken."""
    from .glue import ModelSlave, Var

    VARIABLES = (
        Var("k", 1, "fixed", start=2.0, unit="1", description="gain", min=-10.0, max=10.0),
        Var("n", 2, "fixed", "Integer", 1, description="multiplier", min=1, max=10),
        Var("label", 3, "fixed", "String", "gain", description="a name"),
        Var("enabled", 4, "fixed", "Boolean", True, description="gain on"),
        Var("u", 5, "input", start=0.0, unit="rad", display_unit="deg", description="input angle"),
        Var("y", 6, "output", unit="rad", display_unit="deg", description="output angle", depends=("u",)),
        Var("count", 7, "output", "Integer", 0, description="steps taken"),
    )


    class Gain(ModelSlave):
        """y = k n u."""

        VARIABLES = VARIABLES
        description = "A gain for the declaration test"

        def build(self):
            self.model = True
            self.values["count"] = 0
            self._output()

        def advance(self, t, h):
            self.values["count"] += 1
            self._output()

        def _output(self):
            v = self.values
            self.publish(y=v["k"] * v["n"] * self.inputs()[0] if v["enabled"] else 0.0)

        def save_model(self):
            return self.values["count"]

        def restore_model(self, saved):
            self.values["count"] = saved
''')


@pytest.fixture(scope="module")
def gain(tmp_path_factory):
    """The Gain FMU built from the adapter above (one file, nothing else declared)."""
    from fmus.build import build_fmus
    folder = tmp_path_factory.mktemp("gain")
    adapter = folder / "gain.py"
    adapter.write_text(ADAPTER)
    (path,) = build_fmus(folder / "out", adapters={"Gain": adapter})
    return path


def test_model_description_comes_from_the_declaration(gain):
    """Causality, variability, initial, start, unit, display unit, range, description and the
    ModelStructure (Outputs and InitialUnknowns) all follow the declarations."""
    md = read_model_description(str(gain))
    v = {x.name: x for x in md.modelVariables}
    k = v["k"]
    assert (k.causality, k.variability, k.initial, k.start) == ("parameter", "fixed", "exact", "2.0")
    assert (v["k"].min, v["k"].max, v["k"].description) == ("-10.0", "10.0", "gain")
    assert (v["n"].type, v["n"].min, v["n"].max) == ("Integer", "1", "10")
    assert (v["label"].type, v["label"].start) == ("String", "gain")
    assert (v["enabled"].type, v["enabled"].start) == ("Boolean", "true")
    u = v["u"]
    assert (u.causality, u.variability, u.unit, u.displayUnit) == ("input", "continuous", "rad", "deg")
    assert (v["y"].causality, v["y"].initial) == ("output", "calculated")
    assert (v["count"].causality, v["count"].variability) == ("output", "discrete")
    outputs = {u.variable.name: {d.name for d in u.dependencies} for u in md.outputs}
    assert outputs == {"y": {"u"}, "count": set()}
    initial = {u.variable.name: {d.name for d in u.dependencies} for u in md.initialUnknowns}
    assert initial["y"] == initial["count"] == {"k", "n", "label", "enabled", "u"}


def test_binary_table_comes_from_the_declaration(gain, tmp_path):
    """The variable table compiled into the binary (generated from the declarations) lists every
    variable of the modelDescription with its value reference, causality and type."""
    import ctypes

    class Variable(ctypes.Structure):
        _fields_ = [("vr", ctypes.c_uint), ("kind", ctypes.c_ubyte), ("type", ctypes.c_ubyte),
                    ("name", ctypes.c_char_p), ("start", ctypes.c_double), ("start_string", ctypes.c_char_p),
                    ("has_min", ctypes.c_int), ("has_max", ctypes.c_int), ("min", ctypes.c_double),
                    ("max", ctypes.c_double), ("structural", ctypes.c_ubyte), ("dim_vr", ctypes.c_uint)]

    class Info(ctypes.Structure):
        _fields_ = [("model", ctypes.c_char_p), ("guid", ctypes.c_char_p), ("n_vars", ctypes.c_uint),
                    ("vars", ctypes.POINTER(Variable)), ("n_values", ctypes.c_uint)]

    with zipfile.ZipFile(gain) as z:
        z.extract("binaries/linux64/Gain.so", tmp_path)
    info = Info.in_dll(ctypes.CDLL(str(tmp_path / "binaries/linux64/Gain.so")), "AFC_MODEL_INFO")
    kinds, types = ("fixed", "input", "output", "local"), ("Real", "Integer", "Boolean", "String")
    table = [(v.vr, kinds[v.kind], types[v.type], v.name.decode()) for v in info.vars[:info.n_vars]]
    md = read_model_description(str(gain))
    assert info.guid.decode() == md.guid
    assert table == [(x.valueReference, "fixed" if x.causality == "parameter" else x.causality, x.type, x.name)
                     for x in md.modelVariables]


def test_values_through_fmpy(gain):
    """In Initialization Mode y = k n u from the values set; a step counts; a rollback restores;
    an Integer outside its declared range is refused."""
    from fmpy.fmi1 import FMICallException
    f = OpenFMU(gain, instance="gain")
    try:
        f.fmu.setupExperiment(startTime=0.0)
        f.fmu.enterInitializationMode()
        f.set(k=1.5, n=3, u=math.radians(2.0))
        assert f.get("y") == pytest.approx(4.5 * math.radians(2.0), rel=1e-15)
        with pytest.raises(FMICallException):
            f.set(n=11)
        assert any("n = 11" in m for m in f.errors())
        f.fmu.exitInitializationMode()
        state = f.fmu.getFMUstate()
        f.fmu.doStep(0.0, 0.1)
        f.fmu.doStep(0.1, 0.1)
        assert f.get("count") == 2
        f.fmu.setFMUstate(state)
        assert f.get("count") == 0
        assert f.get("label") == b"gain" and f.get("enabled") == 1
    finally:
        f.close()


def test_inputs_and_outputs_reach_their_value_references_in_any_order():
    """The hot path's reader and writers hit each variable's own value reference, whether the
    variables follow each other (one block) or are declared between others."""
    from fmus.glue import ModelSlave, Var

    class Mixed(ModelSlave):
        VARIABLES = (Var("a", 1, "input", start=1.0), Var("y", 2, "output"), Var("b", 3, "input", start=2.0),
                     Var("c", 4, "output"), Var("d", 5, "output"))

    slave = Mixed(instance_name="mixed", resources=".")
    assert slave.inputs() == (1.0, 2.0)  # a and b are not neighbours
    slave.values["a"] = -3.5
    assert slave.inputs() == (-3.5, 2.0)
    slave.output_writer(("c", "d"))(3.0, 4.0)  # neighbours: one block
    slave.output_writer(("y", "d"))(5.0, 6.0)  # not neighbours
    assert [slave.values[n] for n in ("y", "c", "d", "a", "b")] == [5.0, 3.0, 6.0, -3.5, 2.0]


def test_value_references_are_the_declarations_own_and_unique():
    """A value reference is declared with its variable (a reordered list keeps every one), and a
    name or a value reference declared twice is refused."""
    from fmus.glue import ModelSlave, Var

    class Reordered(ModelSlave):
        VARIABLES = (Var("y", 7, "output"), Var("a", 3, "input", start=1.0), Var("b", 5, "input", start=2.0))

    slave = Reordered(instance_name="reordered", resources=".")
    assert slave.inputs() == (1.0, 2.0)
    assert len(slave._real) == 8  # up to the largest value reference
    slave.publish(y=4.0)
    assert slave._real[7] == 4.0

    for variables, needle in [((Var("a", 1, "input"), Var("b", 1, "input")), "value reference 1"),
                              ((Var("a", 1, "input"), Var("a", 2, "input")), "'a' is declared twice")]:
        class Twice(ModelSlave):
            VARIABLES = variables
        with pytest.raises(ValueError, match=needle):
            Twice(instance_name="twice", resources=".")
    with pytest.raises(ValueError, match="value reference 0"):
        Var("z", 0, "input")
