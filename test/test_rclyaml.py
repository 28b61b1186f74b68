"""rcl_scalar's Python reading of the common number spellings gives what the C library's
strtoll/strtod read (as rcl does): the same value, type and sign, on spellings of every
sort, seeded."""
import math
import struct

import numpy as np

from tslip_vp.rclyaml import _rcl_scalar_c, rcl_scalar


def same(a, b) -> bool:
    if type(a) is not type(b):
        return False
    if isinstance(a, float):
        return struct.pack("<d", a) == struct.pack("<d", b) or (math.isnan(a) and math.isnan(b))
    return a == b


def test_python_reading_is_the_c_librarys_on_every_spelling():
    rng = np.random.default_rng(5)
    texts = ["0", "-0", "+0", "7", "+7", "-7", "010", "-010", "0x1A", "1e3", "1E3", "1.", ".5",
             "-.5", "1.5", "-0.0", "0.0", "1_000", "1.5e", "1.5e+", "1.5e-06", "1.5E+99",
             "9223372036854775807", "9223372036854775808", "-9223372036854775809",
             "123456789012345678", "1234567890123456789", "1.0e400", "1.0e-400", "inf", ".inf",
             "nan", "1,5", " 1", "1 ", "١٢", "１２", "0.1234567890123456789012", "12.5e5x"]
    for x in np.concatenate([rng.normal(size=200), 10.0 ** rng.uniform(-30, 30, 200),
                             -(10.0 ** rng.uniform(-320, 308, 200))]):
        texts += [repr(float(x)), f"{x:.3f}", f"{x:.20e}", f"{x:e}"]
    texts += [str(int(v)) for v in rng.integers(-2**62, 2**62, 100)]
    fast = 0
    for t in texts:
        assert same(rcl_scalar(t), _rcl_scalar_c(t)), (t, rcl_scalar(t), _rcl_scalar_c(t))
        fast += type(_rcl_scalar_c(t)) in (int, float)
    assert fast > 700          # most of the corpus is numbers
