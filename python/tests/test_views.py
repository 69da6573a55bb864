"""Zero copy where promised: a trajectory's arrays are read-only numpy views of the
library's own buffer, the same memory every time, alive as long as any view is."""

import gc

import numpy as np

import granlat
from conftest import BATH


def test_trajectory_arrays_are_views_of_one_buffer():
    t = granlat.simulate(granlat.Scene.from_toml(BATH))["trajectory"]
    a, b = t.displacements, t.displacements
    assert a.shape == (len(t), t.size**2, 2)
    assert not a.flags.owndata and not a.flags.writeable
    assert np.shares_memory(a, b)
    assert a.__array_interface__["data"][0] == b.__array_interface__["data"][0]
    assert a.base is t  # the view keeps the trajectory alive
    s = t.sites
    assert not s.flags.owndata and s.base is t and s.shape == (t.size**2, 2)
    # The trajectory goes, its view stays valid.
    first = float(a[1, 3, 0])
    del t, b
    gc.collect()
    assert float(a[1, 3, 0]) == first
    # Read-only: no one writes into the library's memory behind its back.
    try:
        a[0, 0, 0] = 1.0
    except ValueError:
        pass
    else:
        raise AssertionError("a trajectory view was writable")
