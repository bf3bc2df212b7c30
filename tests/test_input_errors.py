"""Bad input to mhb, records and system raises the project's errors, naming the field."""

from types import SimpleNamespace

import numpy as np
import pytest

from piezobeam.errors import ParameterError, PiezobeamError, UnitError
from piezobeam.mhb.fourier import fourier_basis
from piezobeam.mhb.model import model_rates
from piezobeam.records import Record
from piezobeam.system import default_system
from piezobeam.system.units import to_si


@pytest.mark.parametrize("call, field", [
    (lambda: Record(response=np.zeros(8), quantity="strain", sample_rate_hz=100.0, start_s=0.0,
                    frequency_hz=1.0), "quantity"),
    (lambda: fourier_basis(3, 6), "samples"),
    (lambda: model_rates(SimpleNamespace(rates=3)), "rates"),
    (lambda: default_system().material("no such ceramic"), "material"),
])
def test_bad_values_raise_a_parameter_error_naming_the_field(call, field):
    with pytest.raises(ParameterError) as info:
        call()
    assert info.value.field == field and str(info.value).startswith(f"{field}: ")
    assert isinstance(info.value, PiezobeamError) and isinstance(info.value, ValueError)


def test_an_unknown_material_lists_the_system_s_materials():
    system = default_system()
    with pytest.raises(ParameterError) as info:
        system.material("no such ceramic")
    assert all(repr(m.name) in str(info.value) for m in system.materials)


@pytest.mark.parametrize("text", ["1 furlongz", "1 kg", "mm", "1 (m"])
def test_unreadable_quantities_raise_a_unit_error(text):
    with pytest.raises(UnitError) as info:
        to_si(text, "length")
    # a PiezobeamError for the command line, a ValueError for code written against the builtin
    assert isinstance(info.value, PiezobeamError) and isinstance(info.value, ValueError)


def test_simulated_records_take_the_frequency_by_keyword():
    from piezobeam.integrate.examples import single_mode
    from piezobeam.records import simulated_records

    model = single_mode(d=0.5, c=(2 * np.pi * 5) ** 2, eps1=1e3)
    with pytest.raises(PiezobeamError, match="frequency_hz="):
        simulated_records(model, 0.0, [4.0], 1.0, duration_s=1.0)
    records = simulated_records(model, point=0.0, frequency_hz=[4.0], voltage=1.0, duration_s=1.0,
                                sample_rate_hz=400)
    assert len(records.records) == 1 and records.records[0].frequency_hz == 4.0
