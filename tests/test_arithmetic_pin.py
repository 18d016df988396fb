"""The suite runs on one arithmetic path on every x86-64 CPU with AVX2 (``tests/conftest.py``)."""

from __future__ import annotations

import pytest


@pytest.fixture(autouse=True)
def _pinned_here(arithmetic_pinned):
    if not arithmetic_pinned:
        pytest.skip("not an x86-64 CPU with AVX2 and FMA: nothing is pinned")


def test_every_openblas_loaded_runs_its_haswell_kernels():
    import casadi  # noqa: F401  (its OpenBLAS too, once loaded)
    import numpy  # noqa: F401
    import scipy.linalg  # noqa: F401
    from threadpoolctl import threadpool_info

    blas = [i for i in threadpool_info() if i.get("internal_api") == "openblas"]
    assert blas, "no OpenBLAS loaded"
    assert {i["architecture"] for i in blas} == {"Haswell"}, blas


def test_numpy_runs_none_of_its_avx512_loops():
    from numpy._core._multiarray_umath import __cpu_features__

    assert not any(v for k, v in __cpu_features__.items() if k.startswith("AVX512") or k == "X86_V4")
